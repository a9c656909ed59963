# Quad-X airframes from 0.5 to 3 kg around the Iris (common/dynamics/vehicle_family.hpp
# says how each number is drawn): a 5-inch-class 0.5 kg quad with 250 mm arms
# spinning up to about 1,900 rad/s, to a 3 kg one with 650 mm arms and
# 15-inch-class propellers at about 780 rad/s. Campaigns name it with
# `vehicle_family:`; each flight draws its own vehicle from it, recorded with
# the flight (the recording's meta "flight N vehicle").
name: quadx-0.5-3kg
description: "quad-X, 0.5-3 kg, thrust-to-weight 1.8-2.8, the Iris's geometry scaled"
base: iris.yaml
mass: [0.5, 3.0]                  # [kg]
size_exponent: 0.5                # arms scale as (mass / 1.5 kg)^0.5
size_jitter: [0.9, 1.1]
inertia_jitter: [0.85, 1.15]      # per axis, over mass x size^2
speed_exponent: -1.0              # top rotor speed scales as 1 / size
speed_jitter: [0.9, 1.1]
thrust_to_weight: [1.8, 2.8]      # all four at top speed over the weight (the Iris: 1.92)
moment_constant: [0.04, 0.08]     # [m] (the Iris: 0.06)
motor_tau_up: [0.010, 0.018]      # [s] at the Iris's size, times size (the Iris: 0.0125)
tau_down_ratio: [1.6, 2.4]        # (the Iris: 2)
imbalance_fraction: [0.03, 0.12]  # each propeller's residual imbalance over its hover thrust (the Iris: 7-10%)
drag_jitter: [0.7, 1.4]
gyro_noise_scale: [0.5, 3.0]      # log-uniform, over the Iris's densities and random walks
accel_noise_scale: [0.5, 3.0]
