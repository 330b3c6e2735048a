# vbi_ros topic contract (source of truth; docs/contract.md is rendered from this file by
# `python -m vbi_ros.bags.contract --markdown`, and a test checks the two agree).
#
# Only standard ROS 2 Jazzy interfaces. Units SI. Axes REP 103: frame `bridge` has x along the
# bridge from its left support (m), y to the left, z up. "Gravity excluded" everywhere: an
# accelerometer at rest reads 0 (a real MEMS/piezo sensor reads +9.81 m/s^2 or is AC-coupled).
contract_version: 1
ros_distro: jazzy
sim_epoch_default: 1.0            # s; every header stamp and /clock value is epoch + t_sim
frames:
  bridge: "fixed world frame: origin at the left support on the deck surface, x along the
    bridge (m), y left, z up; deflection w(x,t) is positive up"
  "{sensor_id}": "a frame at the sensor's position on the bridge, axes parallel to `bridge`"
  "{vehicle_id}/base_link": "vehicle body frame at the reference point (centre), x forward
    (direction of travel), y left, z up; rolls and pitches with the body"
  "{vehicle_id}/imu_link": "body accelerometer frame, axes as {vehicle_id}/base_link"
  "{vehicle_id}/axle{k}": "axle k (1 = front) frame at the axle centre, axes as base_link"
  "{vehicle_id}/{wheel}_contact": "tyre contact point of wheel {wheel}, axes as `bridge`"

# QoS profiles (rosbag2 v9 spelling). Durations not listed are "infinite" (RMW default).
qos_profiles:
  sensor:
    reliability: reliable
    durability: volatile
    history: keep_last
    # depth = max(min_depth, ceil(depth_seconds * rate_hz)): a subscriber (recorder, pipeline)
    # that stalls for up to depth_seconds (GC pause, disk flush, executor backlog at start-up)
    # still gets every sample, because RELIABLE only redelivers what is still in the writer's
    # history. 5 s at 200 Hz = 1000 Imu samples = 0.3 MB per topic: cheap.
    depth_seconds: 5.0
    min_depth: 10
  clock:
    # what simulators publish (rclcpp::ClockQoS) and what rclpy's TimeSource subscribes with
    # (QoSProfile(depth=1, reliability=BEST_EFFORT)); only the latest time matters.
    reliability: best_effort
    durability: volatile
    history: keep_last
    depth: 1
  latched:
    # a late joiner (recorder, notebook) still gets the one ground-truth message.
    reliability: reliable
    durability: transient_local
    history: keep_last
    depth: 1
  status:
    reliability: reliable
    durability: volatile
    history: keep_last
    depth: 10

topics:
  clock:
    name: /clock
    type: rosgraph_msgs/msg/Clock
    qos: clock
    rate_hz: 100.0
    what: simulation time (published only by the live sim node and by play with --clock)
    fields:
      - {path: clock, meaning: "sim time = epoch + t", unit: s (sec + nanosec)}
  bridge_accel:
    name: /vbi/bridge/accel/{sensor_id}
    type: sensor_msgs/msg/Imu
    qos: sensor
    rate_hz: 200.0
    frame_id: "{sensor_id}"
    what: bridge accelerometer
    fields:
      - {path: linear_acceleration.z, primary: true, unit: m/s^2,
         meaning: "vertical acceleration of the deck at the sensor, z up, gravity excluded"}
      - {path: linear_acceleration.x, const: 0.0, unit: m/s^2, meaning: not measured}
      - {path: linear_acceleration.y, const: 0.0, unit: m/s^2, meaning: not measured}
      - {path: "linear_acceleration_covariance[8]", unit: (m/s^2)^2,
         meaning: "noise variance of z; all other entries 0 (x, y are exactly 0 by definition)"}
      - {path: "orientation_covariance[0]", const: -1.0, meaning: "orientation unknown"}
      - {path: "angular_velocity_covariance[0]", const: -1.0, meaning: "angular velocity not measured"}
  bridge_strain:
    name: /vbi/bridge/strain/{sensor_id}
    type: geometry_msgs/msg/Vector3Stamped
    qos: sensor
    rate_hz: 100.0
    frame_id: "{sensor_id}"
    what: bridge strain gauge (no standard strain message exists; this is the documented choice)
    fields:
      - {path: vector.x, primary: true, unit: m/m,
         meaning: "longitudinal strain at the bottom fibre under the sensor, tension positive
           (sagging gives +); = +c_bottom(x) * w''(x) with w up positive"}
      - {path: vector.y, const: 0.0, unit: m/m, meaning: unused}
      - {path: vector.z, const: 0.0, unit: m/m, meaning: unused}
  bridge_displacement:
    name: /vbi/bridge/displacement/{sensor_id}
    type: geometry_msgs/msg/PointStamped
    qos: sensor
    rate_hz: 100.0
    frame_id: "{sensor_id}"
    what: bridge displacement transducer
    fields:
      - {path: point.z, primary: true, unit: m,
         meaning: "vertical deflection w of the deck at the sensor, up positive (a loaded
           span reads negative), from the unloaded, undeformed position"}
      - {path: point.x, const: 0.0, unit: m, meaning: "0: the point is the sensor frame origin"}
      - {path: point.y, const: 0.0, unit: m, meaning: unused}
  bridge_temperature:
    name: /vbi/bridge/temperature/{sensor_id}
    type: sensor_msgs/msg/Temperature
    qos: sensor
    rate_hz: 1.0
    frame_id: "{sensor_id}"
    what: structure temperature sensor on the bridge
    fields:
      - {path: temperature, primary: true, unit: deg C,
         meaning: "temperature of the structure at the sensor (the simulation's structure
           temperature, the reference temperature T_ref without an environment model)"}
      - {path: variance, unit: (deg C)^2, meaning: "noise variance of temperature; 0 = noise-free
           (as everywhere in this contract; sensor_msgs reads 0 as unknown)"}
  vehicle_odom:
    name: /vbi/vehicle/{vehicle_id}/odom
    type: nav_msgs/msg/Odometry
    qos: sensor
    rate_hz: 50.0
    frame_id: bridge
    child_frame_id: "{vehicle_id}/base_link"
    what: vehicle position and body motion
    fields:
      - {path: pose.pose.position.x, primary: true, unit: m,
         meaning: "vehicle reference point (centre) x along the bridge (negative on the approach)"}
      - {path: pose.pose.position.y, unit: m, meaning: "lateral lane offset, + left"}
      - {path: pose.pose.position.z, unit: m,
         meaning: "body bounce at the reference point, up positive, from static equilibrium"}
      - {path: pose.pose.orientation, unit: quaternion (x y z w),
         meaning: "q = Rz(yaw) Ry(pitch) Rx(roll); roll about +x (left side up positive),
           pitch about +y (REP 103: nose down positive), yaw 0 travelling +x, pi travelling -x"}
      - {path: pose.covariance, unit: "m^2 / rad^2",
         meaning: "row-major 6x6 (x y z roll pitch yaw); diagonal = sensor-model noise
           variance of each component, 0 = exact (noise-free); off-diagonal 0"}
      - {path: twist.twist.linear.x, unit: m/s, meaning: "forward speed (child frame, > 0)"}
      - {path: twist.twist.linear.z, unit: m/s, meaning: "bounce rate, up positive"}
      - {path: twist.twist.angular.x, unit: rad/s, meaning: roll rate}
      - {path: twist.twist.angular.y, unit: rad/s, meaning: pitch rate}
      - {path: twist.twist.linear.y, const: 0.0, unit: m/s, meaning: "0 (no lateral motion)"}
      - {path: twist.twist.angular.z, const: 0.0, unit: rad/s, meaning: "0 (straight bridge)"}
      - {path: twist.covariance, unit: "(m/s)^2 / (rad/s)^2", meaning: "as pose.covariance"}
  vehicle_imu:
    name: /vbi/vehicle/{vehicle_id}/imu
    type: sensor_msgs/msg/Imu
    qos: sensor
    rate_hz: 200.0
    frame_id: "{vehicle_id}/imu_link"
    what: body accelerometer at a point of the vehicle body
    fields:
      - {path: linear_acceleration.z, primary: true, unit: m/s^2,
         meaning: "vertical acceleration of the body at the sensor point, up +, gravity excluded"}
      - {path: linear_acceleration.x, const: 0.0, unit: m/s^2, meaning: not measured}
      - {path: linear_acceleration.y, const: 0.0, unit: m/s^2, meaning: not measured}
      - {path: angular_velocity.x, unit: rad/s, meaning: "body roll rate"}
      - {path: angular_velocity.y, unit: rad/s, meaning: "body pitch rate (nose down +)"}
      - {path: angular_velocity.z, const: 0.0, unit: rad/s, meaning: "0 (straight bridge)"}
      - {path: linear_acceleration_covariance, unit: (m/s^2)^2, meaning: "diag = noise variance"}
      - {path: angular_velocity_covariance, unit: (rad/s)^2, meaning: "diag = noise variance"}
      - {path: "orientation_covariance[0]", const: -1.0, meaning: "orientation not published here (see odom)"}
  axle_imu:
    name: /vbi/vehicle/{vehicle_id}/axle{k}/imu
    type: sensor_msgs/msg/Imu
    qos: sensor
    rate_hz: 200.0
    frame_id: "{vehicle_id}/axle{k}"
    what: axle accelerometer (k = 1 front axle, 2, ...); unsprung mass vertical acceleration
    fields:
      - {path: linear_acceleration.z, primary: true, unit: m/s^2,
         meaning: "vertical acceleration of the axle, up +, gravity excluded"}
      - {path: linear_acceleration.x, const: 0.0, unit: m/s^2, meaning: not measured}
      - {path: linear_acceleration.y, const: 0.0, unit: m/s^2, meaning: not measured}
      - {path: "linear_acceleration_covariance[8]", unit: (m/s^2)^2,
         meaning: "noise variance of z; all other entries 0"}
      - {path: "orientation_covariance[0]", const: -1.0, meaning: "orientation unknown"}
      - {path: "angular_velocity_covariance[0]", const: -1.0, meaning: "angular velocity not measured"}
  contact:
    name: /vbi/vehicle/{vehicle_id}/contact/{wheel}
    type: geometry_msgs/msg/WrenchStamped
    qos: sensor
    rate_hz: 200.0
    frame_id: "{vehicle_id}/{wheel}_contact"
    what: tyre contact force of one wheel ({wheel} = the vehicle model's wheel name)
    fields:
      - {path: wrench.force.z, primary: true, unit: N,
         meaning: "force the road/deck pushes up on the tyre (compression +); < 0 means
           lift-off in the linear tyre model (also flagged in /diagnostics)"}
      - {path: wrench.force.x, const: 0.0, unit: N, meaning: "0 (no traction model)"}
      - {path: wrench.force.y, const: 0.0, unit: N, meaning: "0"}
      - {path: wrench.torque, const: 0.0, unit: N m, meaning: "0"}
  ground_truth:
    name: /vbi/ground_truth
    type: std_msgs/msg/String
    qos: latched
    rate_hz: 0.0                  # published once at start (latched)
    what: "ground truth for SHM pipelines, also stored in the bag's custom data (that of the
      start); with a damage timeline re-published at every change, stamped with the sim time
      it takes effect"
    fields:
      - {path: data, primary: true, unit: JSON text,
         meaning: "object: cracks [{x (m), depth (m), flexibility (m)}], frequencies_intact_hz,
           frequencies_damaged_hz, vehicles (parameters), sensors, sim_epoch (s), scenario
           (the full resolved scenario); with a damage timeline also damage_state (index),
           t_effective_s (sim s) and damage_timeline (every state); with an environment
           frequencies are at T_ref (frequency_scale sqrt(E(T)/E_ref))"}
  ground_truth_state:
    name: /vbi/ground_truth/state
    type: geometry_msgs/msg/Vector3Stamped
    qos: sensor
    rate_hz: 1.0                  # the scenario's truth_rate (default 1 Hz), sim time
    frame_id: bridge
    what: "true state of the bridge over time (runs with a damage timeline or an environment):
      which damage state is in force, the structure temperature and E(T)/E_ref; with
      /vbi/ground_truth (re-published at every damage change, t_effective_s) a bag alone
      tells which samples are damaged"
    fields:
      - {path: vector.x, primary: true, unit: "-",
         meaning: "index of the damage state in force at the stamp (damage_state of the
           /vbi/ground_truth message with the latest t_effective_s <= stamp; 0 = the
           scenario's own bridge)"}
      - {path: vector.y, unit: deg C, meaning: "structure temperature T at the stamp"}
      - {path: vector.z, unit: "-",
         meaning: "E/E_ref in force at the stamp (held over 10 s blocks); every natural
           frequency is sqrt(vector.z) times the state's frequencies_damaged_hz"}
  ground_truth_traffic:
    name: /vbi/ground_truth/traffic
    type: std_msgs/msg/String
    qos: sensor
    rate_hz: 1.0                  # one message per vehicle (traffic runs), stamped at its deck entry
    what: "traffic ground truth (runs with traffic): one message per vehicle when its front
      wheel reaches the deck (weigh-in-motion truth; traffic vehicles carry no sensors)"
    fields:
      - {path: data, primary: true, unit: JSON text,
         meaning: "object: t_entry_s (sim s), lane, direction (+1 toward +x), template, kind
           (sprung_mass, truck7dof), speed_m_s, gross_mass_kg, index (in its lane)"}
  diagnostics:
    name: /diagnostics
    type: diagnostic_msgs/msg/DiagnosticArray
    qos: status
    rate_hz: 1.0
    what: "solver health: step time, real-time factor, lift-off flags, vehicle on/off bridge"
    fields:
      - {path: status, unit: "-", meaning: "one DiagnosticStatus per component, values as KeyValue strings (SI)"}
  markers:
    name: /vbi/markers
    type: visualization_msgs/msg/MarkerArray
    qos: sensor                   # 5 s of frames: a reliable viewer or recorder gets every one
    rate_hz: 25.0                 # the scenario's output.marker_rate (default 25 Hz), sim time
    frame_id: bridge
    what: "3-D view for RViz / Foxglove: deck deflection exaggerated (node parameter
      marker_scale, 0 = auto), supports, cracks, bridge sensors, vehicles riding the deck;
      published live and written to headless bags"
    fields:
      - {path: markers, unit: m,
         meaning: "markers in frame `bridge`, every header stamped epoch + t; the same ns/id
           set every frame: deck 0 (deflected deck surface, LINE_STRIP, z = scale * w(x)),
           deck 1 (bottom fibre = surface - section height), deck_reference 0 (undeformed),
           supports 0 (TRIANGLE_LIST), cracks k (LINE_LIST: cracked depth of the section),
           crack_labels k, sensors 0 (SPHERE_LIST), sensor_labels k, vehicles i (CUBE body on
           the plane through its wheels), wheels 100 i + j (CYLINDER, red on lift-off),
           vehicle_labels i (TEXT_VIEW_FACING)"}
  # -- SHM harness (docs/shm.md): what a monitoring pipeline reports, so `vbi-ros score` can
  # score it against the ground truth. vbi_ros's reference pipeline (monitor_node,
  # `vbi-ros monitor`) publishes these; a user's own pipeline may publish the same messages.
  # One message per analysis window on each topic, stamped (or keyed) with the window's end.
  shm_modes:
    name: /vbi/shm/modes
    type: std_msgs/msg/String
    qos: status
    rate_hz: 0.016666666666666666   # one per window: every step_s (default 60 s) of sim time
    what: "SHM harness: the modes a pipeline identified in one analysis window (JSON)"
    fields:
      - {path: data, primary: true, unit: JSON text,
         meaning: "object: t_start, t_end (window, sim s), stamp (epoch + t_end, s), sensors
           [ids, the order of shape entries], modes [{frequency_hz, damping_ratio (-),
           shape [per sensor, largest magnitude 1], track (int or null), mac (or null)}],
           temperature_c (or null), vibration_log10 (log10 of the window's RMS acceleration, m/s^2, or null), state (training | normal | alarm); see docs/shm.md"}
  shm_indicator:
    name: /vbi/shm/damage_indicator
    type: geometry_msgs/msg/Vector3Stamped
    qos: status
    rate_hz: 0.016666666666666666
    frame_id: bridge
    what: "SHM harness: damage indicator of one window and its threshold (no standard message
      exists; this is the documented choice); header stamp = epoch + window end"
    fields:
      - {path: vector.x, primary: true, unit: "-",
         meaning: "damage indicator (reference pipeline: Hotelling T^2 of the
           temperature-compensated frequencies); NaN while training or without an indicator"}
      - {path: vector.y, unit: "-", meaning: "alarm threshold of the indicator for this window
           (reference pipeline: Phase II upper control limit); NaN while training"}
      - {path: vector.z, unit: "-", meaning: "number of variables in the indicator (tracked
           modes found in the window); 0 without an indicator"}
  shm_alarm:
    name: /vbi/shm/alarm
    type: diagnostic_msgs/msg/DiagnosticArray
    qos: latched
    rate_hz: 0.016666666666666666
    what: "SHM harness: the pipeline's alarm state after each window (latched: a late joiner
      gets the current state); header stamp = epoch + window end"
    fields:
      - {path: "status[0].level", primary: true, unit: "-",
         meaning: "0 OK = no alarm, 2 ERROR = damage alarm, 3 STALE = not monitoring yet
           (training); status[0].name 'vbi_monitor: damage alarm', message = the state"}
      - {path: "status[0].values", unit: "KeyValue strings",
         meaning: "state (training | normal | alarm), t_end (sim s), indicator, threshold,
           alarm_since (sim s the alarm was raised, '' if none), and, from a pipeline that
           localises, location_x (m along the bridge)"}

# Keys the bag stores about itself: metadata.yaml custom_data and an MCAP metadata record named
# `vbi_ros` in every file hold the same strings (readable without vbi_ros).
custom_data_keys:
  vbi_ros.version: package version that wrote the bag
  vbi_ros.contract_version: contract_version above
  vbi_ros.sim_epoch: "sim epoch (s) as a decimal string: t_sim = stamp - epoch"
  vbi_ros.ground_truth: the /vbi/ground_truth JSON text
  vbi_ros.scenario: the resolved scenario as JSON text
  vbi_ros.monitor: "bags written by `vbi-ros monitor`: the pipeline's configuration and
    sensors (JSON)"
