"""LeRobot policy plugin of Watch-Try-Learn.

LeRobot imports every installed distribution named ``lerobot_policy_*`` when its scripts start
(``lerobot.utils.import_utils.register_third_party_plugins``). Importing this registers the
``wtl_*`` policy configs with ``PreTrainedConfig``; LeRobot then finds each policy class and its
processor factory by its own naming convention, beside the config (``policies/<name>/``).
"""

import policies.factory  # noqa: F401  (registers wtl_bc, wtl_mil, wtl_mil_maml, wtl_trial, wtl_retrial)
