# Nav2 (ROS 2 Jazzy, nav2_bringup) for a Clearpath Jackal on BIRS's map, driven by
# `birs robot --drive nav2` (docs/ros2.md, "Driving through Nav2"). Launch recipe there:
#
#   birs map building.ifc -o maps/            # maps/<storey>.yaml + .pgm, the map frame BIRS plans in
#   ros2 launch nav2_bringup navigation_launch.py params_file:=ros2/nav2_params.yaml use_sim_time:=true
#
# Localisation, one of:
#   - BIRS's AMCL (the default of `birs robot --drive nav2`): BIRS broadcasts map -> odom on /tf and
#     publishes /map per storey (latched). Launch navigation_launch.py only: no map_server, no amcl.
#   - Nav2's amcl (`birs robot --drive nav2 --localisation external`): also launch
#     localization_launch.py with this file and map:=maps/<storey>.yaml; amcl reads BIRS's
#     /initialpose at a lift exit. Then BIRS's own graph must not publish /map as well: BIRS's
#     /map and map_server's are the same cells, but two publishers on /map are one too many;
#     switch map_server to the storey named on /birs/lift (nav2_msgs/srv/LoadMap) after a ride.
#
# Footprint and limits are the Jackal's as BIRS models it (birs_core/navigation/jackal.py:
# 0.508 m x 0.432 m), speeds kept indoor (0.5 m/s; the robot does 2.0). The defaults of Nav2
# Jazzy are kept where nothing here says otherwise.

map_server:
  ros__parameters:
    use_sim_time: false
    yaml_filename: "maps/map.yaml"  # `birs map` output; the storey the robot starts on
    topic_name: "map"
    frame_id: "map"

amcl:
  ros__parameters:
    use_sim_time: false
    base_frame_id: "base_link"
    odom_frame_id: "odom"
    global_frame_id: "map"
    scan_topic: "scan"
    map_topic: "map"
    robot_model_type: "nav2_amcl::DifferentialMotionModel"  # skid steer moves as a unicycle
    laser_model_type: "likelihood_field"
    max_particles: 2000
    min_particles: 500
    update_min_d: 0.25
    update_min_a: 0.2
    transform_tolerance: 0.1  # as BIRS stamps its own map -> odom
    tf_broadcast: true
    set_initial_pose: false  # BIRS publishes /initialpose (the dashboard's, the lift exit's)
    first_map_only: false  # a lift ride republishes /map: restart on the new storey

bt_navigator:
  ros__parameters:
    use_sim_time: false
    global_frame: "map"
    robot_base_frame: "base_link"
    odom_topic: "odom"
    bt_loop_duration: 10
    default_server_timeout: 20
    navigators: ["navigate_to_pose", "navigate_through_poses"]
    navigate_to_pose:
      plugin: "nav2_bt_navigator/NavigateToPoseNavigator"
    navigate_through_poses:
      plugin: "nav2_bt_navigator/NavigateThroughPosesNavigator"
    error_code_names: ["compute_path_error_code", "follow_path_error_code"]

controller_server:
  ros__parameters:
    use_sim_time: false
    controller_frequency: 20.0
    min_x_velocity_threshold: 0.001
    min_theta_velocity_threshold: 0.001
    failure_tolerance: 0.3
    progress_checker_plugins: ["progress_checker"]
    goal_checker_plugins: ["goal_checker"]
    controller_plugins: ["FollowPath"]
    progress_checker:
      plugin: "nav2_controller::SimpleProgressChecker"
      required_movement_radius: 0.5
      movement_time_allowance: 10.0
    goal_checker:
      plugin: "nav2_controller::SimpleGoalChecker"
      xy_goal_tolerance: 0.25  # BIRS's MissionConfig.goal_tolerance
      yaw_goal_tolerance: 6.28  # a room's centre has no heading to reach
      stateful: true
    FollowPath:
      plugin: "nav2_regulated_pure_pursuit_controller::RegulatedPurePursuitController"
      desired_linear_vel: 0.5
      lookahead_dist: 0.6
      min_lookahead_dist: 0.3
      max_lookahead_dist: 0.9
      lookahead_time: 1.5
      rotate_to_heading_angular_vel: 1.8
      transform_tolerance: 0.1
      use_velocity_scaled_lookahead_dist: false
      min_approach_linear_velocity: 0.05
      approach_velocity_scaling_dist: 0.6
      use_collision_detection: true
      max_allowed_time_to_collision_up_to_carrot: 1.0
      use_regulated_linear_velocity_scaling: true
      use_cost_regulated_linear_velocity_scaling: false
      regulated_linear_scaling_min_radius: 0.9
      regulated_linear_scaling_min_speed: 0.25
      use_rotate_to_heading: true
      allow_reversing: false
      rotate_to_heading_min_angle: 0.785
      max_angular_accel: 3.2
      max_robot_pose_search_dist: 10.0

local_costmap:
  local_costmap:
    ros__parameters:
      use_sim_time: false
      update_frequency: 5.0
      publish_frequency: 2.0
      global_frame: "odom"
      robot_base_frame: "base_link"
      rolling_window: true
      width: 4
      height: 4
      resolution: 0.05  # `birs map`'s default
      footprint: "[[0.254, 0.216], [0.254, -0.216], [-0.254, -0.216], [-0.254, 0.216]]"
      plugins: ["voxel_layer", "inflation_layer"]
      voxel_layer:
        plugin: "nav2_costmap_2d::ObstacleLayer"
        enabled: true
        observation_sources: "scan"
        scan:
          topic: "/scan"
          max_obstacle_height: 2.0
          clearing: true
          marking: true
          data_type: "LaserScan"
          raytrace_max_range: 10.0
          obstacle_max_range: 4.0  # BIRS's MissionConfig.obstacle_range
      inflation_layer:
        plugin: "nav2_costmap_2d::InflationLayer"
        cost_scaling_factor: 10.0  # BIRS's CostmapConfig
        inflation_radius: 0.55

global_costmap:
  global_costmap:
    ros__parameters:
      use_sim_time: false
      update_frequency: 1.0
      publish_frequency: 1.0
      global_frame: "map"
      robot_base_frame: "base_link"
      resolution: 0.05
      track_unknown_space: true
      footprint: "[[0.254, 0.216], [0.254, -0.216], [-0.254, -0.216], [-0.254, 0.216]]"
      plugins: ["static_layer", "obstacle_layer", "inflation_layer"]
      static_layer:
        plugin: "nav2_costmap_2d::StaticLayer"
        map_topic: "/map"  # BIRS's (or map_server's): a new storey's map after a lift ride
        map_subscribe_transient_local: true
      obstacle_layer:
        plugin: "nav2_costmap_2d::ObstacleLayer"
        enabled: true
        observation_sources: "scan"
        scan:
          topic: "/scan"
          max_obstacle_height: 2.0
          clearing: true
          marking: true
          data_type: "LaserScan"
          raytrace_max_range: 10.0
          obstacle_max_range: 4.0
      inflation_layer:
        plugin: "nav2_costmap_2d::InflationLayer"
        cost_scaling_factor: 10.0
        inflation_radius: 0.55

planner_server:
  ros__parameters:
    use_sim_time: false
    expected_planner_frequency: 20.0
    planner_plugins: ["GridBased"]
    GridBased:
      plugin: "nav2_navfn_planner::NavfnPlanner"  # A* on the costmap, as BIRS's own legs
      tolerance: 0.3
      use_astar: true
      allow_unknown: false

behavior_server:
  ros__parameters:
    use_sim_time: false
    local_costmap_topic: "local_costmap/costmap_raw"
    global_costmap_topic: "global_costmap/costmap_raw"
    local_footprint_topic: "local_costmap/published_footprint"
    global_footprint_topic: "global_costmap/published_footprint"
    cycle_frequency: 10.0
    behavior_plugins: ["spin", "backup", "drive_on_heading", "wait"]
    spin:
      plugin: "nav2_behaviors::Spin"
    backup:
      plugin: "nav2_behaviors::BackUp"
    drive_on_heading:
      plugin: "nav2_behaviors::DriveOnHeading"
    wait:
      plugin: "nav2_behaviors::Wait"
    local_frame: "odom"
    global_frame: "map"
    robot_base_frame: "base_link"
    transform_tolerance: 0.1
    simulate_ahead_time: 2.0
    max_rotational_vel: 1.0
    min_rotational_vel: 0.4
    rotational_acc_lim: 3.2

waypoint_follower:
  ros__parameters:
    use_sim_time: false
    loop_rate: 20
    stop_on_failure: true
    waypoint_task_executor_plugin: "wait_at_waypoint"
    wait_at_waypoint:
      plugin: "nav2_waypoint_follower::WaitAtWaypoint"
      enabled: true
      waypoint_pause_duration: 0  # BIRS's rooms are scanned on the way, not by stopping

velocity_smoother:
  ros__parameters:
    use_sim_time: false
    smoothing_frequency: 20.0
    scale_velocities: false
    feedback: "OPEN_LOOP"
    max_velocity: [0.5, 0.0, 2.0]
    min_velocity: [-0.5, 0.0, -2.0]
    max_accel: [1.0, 0.0, 3.2]
    max_decel: [-1.0, 0.0, -3.2]
    odom_topic: "odom"
    deadband_velocity: [0.0, 0.0, 0.0]
    velocity_timeout: 1.0
