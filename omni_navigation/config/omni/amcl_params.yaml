# AMCL, "omni" profile (default): the omni robot's own settings. Each value is justified below;
# the report's value is given where it differs.

# --- filter ---
min_particles: 500           # as the report: enough for tracking in the maze
max_particles: 3000          # as the report; 3,000 x 180 beams costs ~6 ms (bench/amcl_update.py)
kld_err: 0.02                # as the report
kld_z: 0.99                  # ROS default
update_min_d: 0.10           # report 0.20: the omni base strafes and turns on the spot; 0.10 m
update_min_a: 0.10           # and 0.10 rad keep the cloud tight (an update costs only ~6 ms)
resample_interval: 1         # as the report
transform_tolerance: 0.5     # as the report: the lidar runs at 5 Hz, map->odom must bridge 0.2 s
recovery_alpha_slow: 0.001   # report 0 (off): the ROS wiki's suggested values, so a lost or
recovery_alpha_fast: 0.1     # kidnapped robot gets random particles and relocalises
initial_pose_x: 0.0          # the maze spawn (0, 0, 0)
initial_pose_y: 0.0
initial_pose_a: 0.0
initial_cov_xx: 0.25         # ROS default (0.5 m)^2
initial_cov_yy: 0.25
initial_cov_aa: 0.0685       # ROS default (pi/12)^2
gui_publish_rate: 10.0       # report 50: the cloud changes only at filter updates
save_pose_rate: 0.5

# --- laser: the simulated 360-beam lidar, 0.12-5.0 m, Gaussian noise 0.01 m, frame sensor_lidar
laser_model_type: likelihood_field  # as the report. likelihood_field_prob (product over beams)
                             # tracks tighter (0.9 cm median in amcl.test) but is overconfident:
                             # after global_localization one update collapses the cloud
laser_min_range: -1.0        # the scan's own range_min (0.12 m)
laser_max_range: 5.0         # report 3.5 (TurtleBot3's LDS): this lidar reaches 5.0 m
laser_max_beams: 180         # as the report: every second beam of 360
laser_z_hit: 0.9             # report 0.5/0.5: a static world and 1 cm noise; z_rand 0.5 makes the
laser_z_rand: 0.1            # weights so flat that the filter converges slowly
laser_z_short: 0.05          # (beam model only)
laser_z_max: 0.05            # (beam model only)
laser_lambda_short: 0.1      # (beam model only)
laser_sigma_hit: 0.1         # report 0.2: two map cells (0.05 m each) cover the map's and the
                             # lidar's error, sharper than 0.2 m for a 5 cm / 2 deg goal; 0.05
                             # tracked no better in amcl.test and tolerates less map error
laser_likelihood_max_dist: 1.0  # beyond 1 m (10 sigma_hit) the hit term is 0 anyway

# --- odometry: encoder + IMU odometry of the four omni wheels (omni_odometry)
odom_model_type: omni-corrected  # report diff: a holonomic base moves sideways, which the diff
                                 # model reads as a turn-drive-turn; "corrected" uses the alphas
                                 # as variances (the uncorrected models use them as std devs)
odom_alpha1: 0.05            # rotation from rotation: the heading comes from the IMU
odom_alpha2: 0.05            # rotation from translation
odom_alpha3: 0.1             # translation from translation: roller slip on the floor
odom_alpha4: 0.05            # translation from rotation
odom_alpha5: 0.1             # strafe from translation: omni rollers slip most sideways
odom_frame_id: odom
base_frame_id: base_footprint
global_frame_id: map
tf_broadcast: true
