# ArduPilot's IMU as a DataFlash log holds it without fast IMU logging: the
# pipeline of config/imu/ardupilot.yaml (1 kHz, 20 Hz low-pass, the 400 Hz
# loop's newest sample), one sample every 40 ms (25 Hz), as the logs of
# ../shared/data/ardupilot-rrc. For the campaign config/campaigns/ardupilot-25.yaml.
name: ardupilot-25
raw_rate: 1000.0          # [Hz] INS_GYRO_RATE 1 kHz
gyro_range: 34.9066       # [rad/s] 2000 deg/s
accel_range: 156.9064     # [m/s^2] 16 g
gyro_cutoff: 20.0         # [Hz] INS_GYRO_FILTER
accel_cutoff: 20.0        # [Hz] INS_ACCEL_FILTER
integration: latest       # the loop reads the newest filtered sample
integration_rate: 400.0   # [Hz] SCHED_LOOP_RATE
output_rate: 25.0        # [Hz] one logged IMU message every 40 ms
stamp: publish            # TimeUS: when the message is written
jitter: 0.0
