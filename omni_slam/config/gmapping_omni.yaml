# slam_gmapping parameters of the omni profile (launch/mapping.launch profile:=omni), for the
# simulated 360-beam, 0.12..5 m lidar at 5 Hz. Differences from the report's file
# (gmapping_params.yaml) and why:
#  - maxRange 5.5 > the lidar's range_max: readings of range_max map free space up to maxUrange
#    instead of being dropped (as in slam_gmapping); clear_no_return true (ours, false in the
#    node as in slam_gmapping, which drops inf): so do the simulated lidar's inf readings, as
#    this profile's figures were measured. A scan of nothing (the robot tipped over) then clears
#    a disc of maxUrange around it; maxUrange 4.5 m: the accurate part of the lidar.
#  - linearUpdate 0.2 m, angularUpdate 0.2 rad, temporalUpdate 1.0 s: updates while the robot
#    moves through the 0.9 m passages, none while it stands still.
#  - particles 30 (slam_gmapping's default): keeps up with 5 Hz scans on two cores.
#  - minimumScore 50 (as the report): a scan matching fewer than ~50 beams keeps odometry.
#  - sigma 0.002 (slam_gmapping 0.05): GMapping divides d^2 by sigma itself, so 0.05 is a kernel
#    of std 0.16 m, too flat for centimetre poses; 0.002 is a std of 3 cm (slam_replay's value).
#  - linearOdometryReliability 10 (ours: GMapping's internal odometry gain, 0 in slam_gmapping):
#    keeps the hill climber from drifting along featureless corridors (they shrink otherwise).
#  - srr, srt, str, stt 0.01 (slam_gmapping 0.1 / 0.2): the error model of the odometry this
#    robot has, which the scan-matched odometry front end takes as its prior (the particles move
#    with the front end's own covariance). bench/odometry_drift.py measures encoders_imu at
#    0.1 % of the path and 0.0005 deg per turn (encoders alone: 0.12 %, 0.0033 rad/rad), so 0.01
#    is still ten times the drift. Where the odometry turns out worse (wheel slip, a gyro bias:
#    tests/integration/slam_maze_bad_odometry.test), the front end widens the prior by what it
#    measures (omni_slam/frontend/scan_odometry.py), so this file needs no change for a worse robot.
#  - no proposal sampling (llsamplerange = lasamplerange = 0, as slam_replay): the optimum itself;
#    sampling around it adds millimetres of noise at every update.
#  Measured before the front end and loop closure (issue 11), which this profile now also runs:
#  bench/slam_maze.py (tour at 0.4 m/s), sigma 0.005 + odometry gain: traj_rmse 0.032 m,
#  slam_gmapping's sigma and no gain 0.052 .. 0.062 m, wall_err 0.009 m either way; then at
#  0.3 m/s with sigma 0.005, noise 0.1 / 0.2 and sampling on: 0.038 .. 0.056 m against 0.0012 m
#  for the odometry alone. The same tour offline (the SDF walls ray-cast, odometry with 0.1 %
#  drift, seeds 0, 1, 2): 0.045 m with those, 0.023 .. 0.040 m with noise 0.01 + sigma 0.002,
#  0.019 .. 0.021 m with sampling off as well (the values here).
base_frame: base_footprint
odom_frame: odom
map_frame: map
map_update_interval: 2.0
maxRange: 5.5
maxUrange: 4.5
clear_no_return: true
sigma: 0.002
kernelSize: 1
lstep: 0.05
astep: 0.05
iterations: 5
lsigma: 0.075
ogain: 3.0
lskip: 0
minimumScore: 50
srr: 0.01
srt: 0.01
str: 0.01
stt: 0.01
linearUpdate: 0.2
angularUpdate: 0.2
temporalUpdate: 1.0
resampleThreshold: 0.5
particles: 30
# The map does not grow: +-20 m around the spawn (the report's file: +-10 m) holds a building
# up to 20 m across from any spawn in it (kitchen1 is 18.7 m; from its west end +-10 m lost
# its east third). 800 x 800 cells cost 12 ms to serialise a map message, 24 ms to read one,
# and the explorer only works on the known part.
xmin: -20.0
ymin: -20.0
xmax: 20.0
ymax: 20.0
delta: 0.05
llsamplerange: 0.0
llsamplestep: 0.01
lasamplerange: 0.0
lasamplestep: 0.005
linearOdometryReliability: 10.0
# Where the front end finds a scan degenerate (a corridor longer than the lidar's reach), the
# particles' own scan match keeps the predicted pose along the corridor. kitchen1 explored
# from (-8, 1) (bench/explore.py --bag, replayed, seeds 0-3): mean wall error 0.021-0.036 m
# with it, 0.030-0.081 m without; the filter had slid 0.1-0.25 m off a front end 0.02-0.06 m
# from the truth. No change in the maze (no degenerate scan there).
frontend_hold_degenerate: true
# The loop closer counts a node as old once 10 m of driving lie between it and here, not only
# after a detour of 10 m (the default, for buildings: omni_slam/loops/closer.py). The maze's passages
# are short out-and-back runs; on a rosbag of slam_maze_bad_odometry.test replayed with this
# file, mean wall error 0.0097 m with false, 0.018 m with true (0.011 m before either rule).
loop_detour: false
