joint_limits:
  joint_1:
    has_velocity_limits: true
    max_velocity: 2.0
    has_acceleration_limits: true
    max_acceleration: 4.0
  joint_2:
    has_velocity_limits: false
    has_acceleration_limits: true
    max_acceleration: 3.5
