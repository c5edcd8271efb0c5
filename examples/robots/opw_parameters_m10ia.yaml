# The Fanuc M-10iA's OPW parameters in the MoveIt OPW plugin's YAML form, as ROS-Industrial
# fanuc_m10ia_support/config/opw_parameters_m10ia.yaml states them; read by
# examples/robots/fanuc-m10ia-yaml.toml (opw = "opw_parameters_m10ia.yaml").
kinematics_solver_geometric_parameters:
  a1: 0.15
  a2: -0.20
  b: 0.0
  c1: 0.45
  c2: 0.60
  c3: 0.64
  c4: 0.10
kinematics_solver_joint_offsets: [0.0, 0.0, -1.57079632679, 0.0, 0.0, 3.14159265359]
kinematics_solver_joint_sign_corrections: [1, 1, -1, -1, -1, -1]
