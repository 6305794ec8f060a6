"""AMCL: KLD-sampling Monte Carlo localization (ROS amcl's algorithms), core and node adapter.

Core modules (no rospy): ``params``, ``map_model``, ``motion_models``, ``sensor_models``, ``pf``,
``localizer``. ROS side: ``conversions`` and ``amcl_node``.
"""
