# AMCL, "report" profile: the values of the report's amcl launch (original repository
# nmc2004nd/Omni_wheel, car_4wd/launch/amcl.launch, TurtleBot3's file), verbatim.
# Load into the amcl node's private namespace (launch/amcl.launch does: profile:=report).
# Frames: odom and base_footprint both exist on this robot, so no name needed correcting
# (the laser frame is not an amcl parameter: amcl takes it from each scan's header).
# Known defect kept on purpose in this profile: a differential-drive motion model on an omni robot.

min_particles: 500
max_particles: 3000
kld_err: 0.02
update_min_d: 0.20
update_min_a: 0.20
resample_interval: 1
transform_tolerance: 0.5
recovery_alpha_slow: 0.00
recovery_alpha_fast: 0.00
initial_pose_x: 0.0
initial_pose_y: 0.0
initial_pose_a: 0.0
gui_publish_rate: 50.0

laser_max_range: 3.5
laser_max_beams: 180
laser_z_hit: 0.5
laser_z_short: 0.05
laser_z_max: 0.05
laser_z_rand: 0.5
laser_sigma_hit: 0.2
laser_lambda_short: 0.1
laser_likelihood_max_dist: 2.0
laser_model_type: likelihood_field

odom_model_type: diff
odom_alpha1: 0.3
odom_alpha2: 0.3
odom_alpha3: 0.3
odom_alpha4: 0.3
odom_frame_id: odom
base_frame_id: base_footprint
