"""Evaluation of the workspace's runs, for the tests, the benches and the demo (no runtime node
imports it): the process harness (:mod:`.procs`), the ground truth of a live run
(:mod:`.ground_truth_ros`, :mod:`.mapping_ros`), a map against the world's truth
(:mod:`.world_truth`, :mod:`.map_metrics`), trajectory metrics (:mod:`.trajectory_metrics`,
``slam_eval``: :mod:`.slam_eval`) and the noisy odometry and relations of the SLAM suite
(:mod:`.log_truth`).
"""
