# A small campaign for a first look (the README's tour, a few seconds on two
# cores): the paper's controller with and without fault compensation over the
# intermittent fault's effectiveness eta and bias u_k. 2 variants x 16 points
# + 2 golden runs = 34 runs. The full study is fault-tolerance.yaml.
name: compensation
description: Fault compensation on and off over eta x u_k, section 5 scenario
base: ../paper.yaml
set:
  components.plant.params.substeps: 5       # as in fault-tolerance.yaml
variants:
  ftc: {}                                   # paper.yaml: compensation on, observer fed the applied torque
  no_ftc:
    components.controller.params.fault_compensation: false
axes:
  eta: {path: faults.paper.params.eta, values: [0.1, 0.4, 0.7, 1.0]}
  u_k: {path: faults.paper.params.u_k, values: [0, 15, 30, 50]}
sampling: grid
report: {x: eta, y: u_k}
