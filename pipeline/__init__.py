"""The Watch-Try-Learn pipeline: stages that materialise versioned LeRobot datasets."""

import logging

# lerobot probes torchcodec at import and logs a long traceback when FFmpeg's shared libraries
# are missing; it then uses PyAV, which is all our datasets need. Keep the warning one line.
logging.getLogger("lerobot.utils.import_utils").setLevel(logging.ERROR)
