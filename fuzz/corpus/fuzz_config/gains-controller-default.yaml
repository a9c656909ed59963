# Default controller: the Iris with the paper's Table 1 gains, every vehicle
# taking off to hover 5 m above its start.
vehicle: ../vehicles/iris.yaml
gains: ../gains/paper_table1.yaml
control_rate: 250.0        # [Hz] nominal; dt comes from the state stamps
peer_timeout: 30.0         # [s] longest wait for a plant (0: forever)
missions:
  default: {type: hover, altitude_m: 5.0}
