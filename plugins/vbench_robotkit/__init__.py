"""What the robot plugins (icub over YARP, ros2 over ROS 2) share; registers nothing.

- :mod:`vbench_robotkit.stimuli`: what is shown to the robot's eyes (:class:`Shown`),
  texture keys, the fixed and the operator's stimulus;
- :mod:`vbench_robotkit.processes`: a simulator's child processes;
- :mod:`vbench_robotkit.cli`: the ``--backend-param KEY=VALUE`` parser of the sims.

The backends' own skeleton (the vergence step, the stop) is :class:`vbench.robot_backend
.RobotBackend`, in the core.
"""
