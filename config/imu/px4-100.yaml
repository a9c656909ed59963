# PX4's sensor_combined through the uXRCE-DDS client's stock rate limit of
# 100 Hz: the pipeline of px4.yaml (IMU_INTEG_RATE 250 Hz), of which the
# client forwards the newest sample every 10 ms with the sample's own stamp,
# so the stream steps 8 and 12 ms in turn.
name: px4-100
raw_rate: 1000.0
gyro_range: 34.9066
accel_range: 156.9064
gyro_cutoff: 0.0
accel_cutoff: 0.0
integration: average
integration_rate: 250.0
output_rate: 100.0        # [Hz] uXRCE-DDS default rate limit of sensor_combined
stamp: sample
jitter: 50.0e-6
