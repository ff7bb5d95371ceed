"""The ROS 1 edge of mbcbf.

Only :mod:`mbcbf.ros.conversions` imports rospy and the messages.  The other modules hold the node
logic as plain Python on numpy arrays and dataclasses, so it is tested without a ROS master:

- :mod:`.params`: param-server dicts -> config dataclasses and obstacle lists;
- :mod:`.safety`: the safety-filter loop (stale/bad inputs, obstacle propagation, requests, labels);
- :mod:`.bridge`: the GVR-Bot bridge (clamp, watchdog, e-stop, angular sign, track speeds);
- :mod:`.unicycle`: the simulated robot's integrator;
- :mod:`.joy_script`: the scripted pad driver used by the demo and the rostests;
- :mod:`.bench`: the odometry -> safe command latency benchmark.
"""
