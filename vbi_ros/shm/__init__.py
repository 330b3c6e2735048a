"""Structural-health monitoring harness: a reference pipeline and the scoring of pipelines.

ROS-free (numpy, scipy, pyOMA2 from the ``[shm]`` extra, imported only when identifying).
Layer: beside ``vbi_ros.bags`` (it reads and writes bags with it); the ROS node
(``vbi_ros.ros.monitor_node``) and the command line (``vbi-ros monitor``, ``vbi-ros score``)
sit above it. One job per module:

- :mod:`~vbi_ros.shm.config` -- :class:`MonitorConfig`, the pipeline's parameters
- :mod:`~vbi_ros.shm.windows` -- sliding windows in sim time
- :mod:`~vbi_ros.shm.identify` -- modal identification of a window (pyOMA2 SSI-cov)
- :mod:`~vbi_ros.shm.tracking` -- mode tracking over windows (frequency + MAC)
- :mod:`~vbi_ros.shm.compensation` -- temperature compensation (linear regression)
- :mod:`~vbi_ros.shm.indicator` -- Hotelling T^2 and its threshold (overlap-aware Phase II)
- :mod:`~vbi_ros.shm.alarm` -- alarm state
- :mod:`~vbi_ros.shm.pipeline` -- :class:`MonitorPipeline`, all of the above in order
- :mod:`~vbi_ros.shm.messages` -- the harness topics' messages (encode, and read back)
- :mod:`~vbi_ros.shm.bagrun` -- the pipeline on a bag, outputs as a bag + CSV
- :mod:`~vbi_ros.shm.truth` -- the ground truth as a timeline of damage states
- :mod:`~vbi_ros.shm.score` -- the metrics; :mod:`~vbi_ros.shm.figure` -- the score figure
"""
from vbi_ros.shm.config import MonitorConfig

__all__ = ["MonitorConfig"]
