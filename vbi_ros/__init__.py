"""vbi_ros: a cracked bridge under moving vehicles, simulated and streamed over ROS 2.

Layers (each imports only the ones before it):

- :mod:`vbi_ros.physics` -- beams, cracks, modes, vehicles, roughness, coupled solver
  (numpy/scipy only, no ROS);
- :mod:`vbi_ros.sim` -- scenario files, the stepping simulation and its sensors;
- :mod:`vbi_ros.bags` -- rosbag2/MCAP writing and reading (rosbags, mcap; no rclpy);
- the application tier, ROS-free: :mod:`vbi_ros.plots` (figures), :mod:`vbi_ros.reproduce`
  (the seed paper's figures redone), :mod:`vbi_ros.sweep` (parameter sweeps on Dask);
- :mod:`vbi_ros.ros` -- thin rclpy nodes;
- :mod:`vbi_ros.cli` -- the ``vbi-ros`` command line.

Units are SI throughout; axes follow REP 103 (x along the bridge, z up).
"""

__all__ = ["__version__"]

__version__ = "0.1.0"
