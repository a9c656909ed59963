# ArduPilot's AP_DDS IMU topic (rt/ap/imu/experimental/data, sensor_msgs/Imu):
# AP_InertialSensor samples the gyro and accelerometer at 1 kHz
# (INS_GYRO_RATE), low-passes them (INS_GYRO_FILTER and INS_ACCEL_FILTER,
# 20 Hz by default; a second-order filter), and the 400 Hz main loop
# (SCHED_LOOP_RATE) reads the filtered values; AP_DDS publishes the newest one
# when more than AP_DDS_DELAY_IMU_TOPIC_MS (5 ms) has passed: every 6 ms,
# 166.7 Hz, stamped when it is published. The harmonic notch is not
# modelled (its centre follows the motors; off unless configured).
name: ardupilot
raw_rate: 1000.0          # [Hz] INS_GYRO_RATE 1 kHz
gyro_range: 34.9066       # [rad/s] 2000 deg/s
accel_range: 156.9064     # [m/s^2] 16 g
gyro_cutoff: 20.0         # [Hz] INS_GYRO_FILTER
accel_cutoff: 20.0        # [Hz] INS_ACCEL_FILTER
integration: latest       # the loop reads the newest filtered sample
integration_rate: 400.0   # [Hz] SCHED_LOOP_RATE
output_rate: 166.66666666666666  # [Hz] one sample per 6 ms
stamp: publish            # header.stamp: when AP_DDS writes it
jitter: 0.0
