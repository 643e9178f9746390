table1_hardpoints_mm:
  front_left: {wheel_centre: [-1233, -760, -120], lca_front: [-1100, -350, -250]}
table4_scenarios: {count: 72, speeds_mps: [5, 7.5, 10]}
table8_observability_rank: {imu: "19-21", imu_deflection: 27}
table10_rmse_symmetric:
  estimator1: {pitch: [0.001, 0.0002, 0.003], roll: [1.0e-4, 2e-5, .nan]}
notes: [a, "b", [1, 2], {k: v}, ~]
