"""stewart-calib's controller integration kit for Python (kit/README.md)."""
from stewart_calib.controller import ControllerClient, Geometry, PoseCommand, rotation  # noqa: F401
