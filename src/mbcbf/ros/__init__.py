"""The ROS 1 edge of mbcbf: it imports the core and mbcbf.perception only, never the simulator (test/test_layers.py).

:mod:`mbcbf.ros.conversions` and :mod:`mbcbf.ros.perception` turn messages into numpy and core objects; the other
modules hold the node logic as plain Python on numpy arrays and dataclasses, so it is tested without a ROS master:

- :mod:`.params`: param-server dicts -> config dataclasses, obstacle lists and x_g's horizon (the filter's);
- :mod:`.safety`: the safety-filter loop (stale/bad inputs, obstacle sources and their propagation, requests,
  labels);
- :mod:`.bridge`: the GVR-Bot bridge (clamp, watchdog, e-stop, angular sign, track speeds);
- :mod:`.frames`, :mod:`.inputs`, :mod:`.faults`: the robot's pose, input sanity, defined failure;
- :mod:`.sim_robot`: the simulated robot node's params;
- :mod:`.run_log`: a run's bag + params -> config.yaml and run.npz (mbcbf.sim.run_report makes the report);
- :mod:`.bench`: the odometry -> safe command latency benchmark and the PointCloud2 decode.

The scripted pad driver of the demo and the rostests (a simulated person) is mbcbf.sim.scripted_pad.
"""
