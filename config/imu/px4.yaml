# PX4's sensor_combined as its uXRCE-DDS client forwards it
# (rt/fmu/out/sensor_combined) with IMU_INTEG_RATE at 250 Hz and the topic's
# rate in dds_topics.yaml raised to 250 Hz (the stock limit is 100 Hz:
# px4-100.yaml). The gyro and accelerometer FIFOs are read at 1 kHz here
# (IMU_GYRO_RATEMAX-independent: sensor_combined integrates every raw sample),
# clipped at the ICM-42688-P's 2000 deg/s and 16 g, and integrated over 4 ms:
# sensor_combined.gyro_rad is delta angle / dt, a boxcar of 4 raw samples.
# IMU_GYRO_CUTOFF (40 Hz) and IMU_ACCEL_CUTOFF (30 Hz) filter only the rate
# controller's input (vehicle_angular_velocity), not sensor_combined.
# Stamps are the integration's end, a driver timestamp up to 50 us early.
name: px4
raw_rate: 1000.0          # [Hz] sensor FIFO rate
gyro_range: 34.9066       # [rad/s] 2000 deg/s
accel_range: 156.9064     # [m/s^2] 16 g
gyro_cutoff: 0.0          # [Hz] none in sensor_combined
accel_cutoff: 0.0         # [Hz]
integration: average      # delta angle / dt
integration_rate: 250.0   # [Hz] IMU_INTEG_RATE
output_rate: 250.0        # [Hz] dds_topics.yaml: sensor_combined rate_limit 250
stamp: sample             # sensor_combined.timestamp: the integration's end
jitter: 50.0e-6           # [s]
