"""LeRobot policy classes of Watch-Try-Learn: BC, MIL, the WTL trial and re-trial policies.

Importing ``policies.factory`` registers their configs with LeRobot's ``PreTrainedConfig``.
"""
