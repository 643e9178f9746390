format: ridesense-reduced-model
version: 1
provenance:
  vehicle_path: "configs/vehicle.yaml"
  vehicle_hash: "82a288c193b7f571"
  tool_version: "0.1.0"
  travel_sweep: {min_m: -0.08, max_m: 0.08, points: 33}
  constraint_domain: {heave_m: 0.04, roll_rad: 0.03, pitch_rad: 0.03, wheel_m: 0.06, samples: 1500, seed: 20260183}
gravity_force: [-14224.5, 0, 0, -309.015, -309.015, -386.514, -386.514]
z_static: [0.364433, 5.58884e-17, 0.0163956, 0.280952, 0.280952, 0.281868, 0.281868]
inverse_mass_static:
  - [0.000687461, -2.89295e-20, -4.0069e-06, 1.65939e-05, 1.65939e-05, 2.71153e-05, 2.71153e-05]
  - [-2.91392e-20, 0.00486282, -1.28082e-19, 3.57013e-05, -3.57013e-05, 1.43883e-05, -1.43883e-05]
  - [-4.0069e-06, -1.28732e-19, 0.00194451, -4.69778e-05, -4.69778e-05, 0.000111289, 0.000111289]
  - [1.65939e-05, 3.57013e-05, -4.69778e-05, 0.030986, 1.26873e-06, -1.92683e-06, -2.1381e-06]
  - [1.65939e-05, -3.57013e-05, -4.69778e-05, 1.26873e-06, 0.030986, -2.1381e-06, -1.92683e-06]
  - [2.71153e-05, 1.43883e-05, 0.000111289, -1.92683e-06, -2.1381e-06, 0.0243786, 7.4145e-06]
  - [2.71153e-05, -1.43883e-05, 0.000111289, -2.1381e-06, -1.92683e-06, 7.4145e-06, 0.0243786]
corners:
  FL:
    strut_length_static_m: 0.481688
    wheel_height_static_m: 0.280952
    roll_lever_m: 0.759434
    pitch_lever_m: -1.23127
    motion_ratio: [0.528012, -0.21751, 1.28422]
    inverse_mass_chassis:
      z_CG: [1.65939e-05, -0.000948591, 0.0340669]
      phi: [3.57013e-05, -0.00520476, 0.118272]
      theta: [-4.69778e-05, 0.00333323, -0.115975]
    inverse_mass_wheel: [0.030986, 0.0433467, -1.55767]
    spring: {stiffness_npm: 50000, damping_nspm: 3000, natural_length_m: 0.6215}
    tyre: {stiffness_npm: 210000, damping_nspm: 500, unloaded_radius_m: 0.3}
    constraint:
      coefficients: [0.48169, 0.528448, 0.399274, -0.650472, -0.528335, -0.0537189, -0.0180383, 0.136282, 0.114298, 0.0288101, 0.0210951, 0.0210741, -0.068024, -0.138219, -0.0596091]
      residual_variance_m2: 1.73194e-09
    residuals:
      motion_ratio: {rms: 9.81064e-05, max_abs: 0.00024511}
      inverse_mass_chassis:
        z_CG: {rms: 3.49963e-07, max_abs: 8.54854e-07}
        phi: {rms: 2.34928e-06, max_abs: 5.20473e-06}
        theta: {rms: 1.15123e-06, max_abs: 2.78794e-06}
      inverse_mass_wheel: {rms: 1.59982e-05, max_abs: 3.90856e-05}
      constraint: {rms: 4.1408e-05, max_abs: 0.000329483}
  FR:
    strut_length_static_m: 0.481688
    wheel_height_static_m: 0.280952
    roll_lever_m: -0.759434
    pitch_lever_m: -1.23127
    motion_ratio: [0.528012, -0.21751, 1.28422]
    inverse_mass_chassis:
      z_CG: [1.65939e-05, -0.000948591, 0.0340669]
      phi: [-3.57013e-05, 0.00520476, -0.118272]
      theta: [-4.69778e-05, 0.00333323, -0.115975]
    inverse_mass_wheel: [0.030986, 0.0433467, -1.55767]
    spring: {stiffness_npm: 50000, damping_nspm: 3000, natural_length_m: 0.6215}
    tyre: {stiffness_npm: 210000, damping_nspm: 500, unloaded_radius_m: 0.3}
    constraint:
      coefficients: [0.481684, 0.528407, -0.399187, -0.650421, -0.528296, -0.0544418, 0.0232897, 0.133426, 0.110883, 0.0292199, -0.0217996, -0.0247149, -0.0606827, -0.13663, -0.0563237]
      residual_variance_m2: 1.62167e-09
    residuals:
      motion_ratio: {rms: 9.81064e-05, max_abs: 0.00024511}
      inverse_mass_chassis:
        z_CG: {rms: 3.49963e-07, max_abs: 8.54854e-07}
        phi: {rms: 2.34928e-06, max_abs: 5.20473e-06}
        theta: {rms: 1.15123e-06, max_abs: 2.78794e-06}
      inverse_mass_wheel: {rms: 1.59982e-05, max_abs: 3.90856e-05}
      constraint: {rms: 4.00681e-05, max_abs: 0.000261923}
  RL:
    strut_length_static_m: 0.513591
    wheel_height_static_m: 0.281868
    roll_lever_m: 0.796423
    pitch_lever_m: 1.32844
    motion_ratio: [0.48905, -0.625387, 2.51913]
    inverse_mass_chassis:
      z_CG: [2.71153e-05, 0.00143705, 0.0383]
      phi: [1.43883e-05, 0.00502212, 0.155665]
      theta: [0.000111289, 0.00533754, 0.145159]
    inverse_mass_wheel: [0.0243786, -0.0530839, -1.41477]
    spring: {stiffness_npm: 50000, damping_nspm: 3000, natural_length_m: 0.6535}
    tyre: {stiffness_npm: 210000, damping_nspm: 500, unloaded_radius_m: 0.3}
    constraint:
      coefficients: [0.513588, 0.490463, 0.388524, 0.651641, -0.490294, -0.153846, -0.307064, -0.41368, 0.308795, -0.110747, -0.417037, 0.303457, -0.263826, 0.415276, -0.153197]
      residual_variance_m2: 2.67404e-09
    residuals:
      motion_ratio: {rms: 0.000114202, max_abs: 0.000313419}
      inverse_mass_chassis:
        z_CG: {rms: 6.98345e-07, max_abs: 1.64441e-06}
        phi: {rms: 4.73031e-06, max_abs: 1.08563e-05}
        theta: {rms: 2.52569e-06, max_abs: 6.07457e-06}
      inverse_mass_wheel: {rms: 2.57885e-05, max_abs: 6.073e-05}
      constraint: {rms: 5.1452e-05, max_abs: 0.00054015}
  RR:
    strut_length_static_m: 0.513591
    wheel_height_static_m: 0.281868
    roll_lever_m: -0.796423
    pitch_lever_m: 1.32844
    motion_ratio: [0.48905, -0.625387, 2.51913]
    inverse_mass_chassis:
      z_CG: [2.71153e-05, 0.00143705, 0.0383]
      phi: [-1.43883e-05, -0.00502212, -0.155665]
      theta: [0.000111289, 0.00533754, 0.145159]
    inverse_mass_wheel: [0.0243786, -0.0530839, -1.41477]
    spring: {stiffness_npm: 50000, damping_nspm: 3000, natural_length_m: 0.6535}
    tyre: {stiffness_npm: 210000, damping_nspm: 500, unloaded_radius_m: 0.3}
    constraint:
      coefficients: [0.513584, 0.490402, -0.388759, 0.651458, -0.490248, -0.153215, 0.302638, -0.406201, 0.30465, -0.11106, 0.408871, -0.300732, -0.250783, 0.40927, -0.152484]
      residual_variance_m2: 2.19671e-09
    residuals:
      motion_ratio: {rms: 0.000114202, max_abs: 0.000313419}
      inverse_mass_chassis:
        z_CG: {rms: 6.98345e-07, max_abs: 1.64441e-06}
        phi: {rms: 4.73031e-06, max_abs: 1.08563e-05}
        theta: {rms: 2.52569e-06, max_abs: 6.07457e-06}
      inverse_mass_wheel: {rms: 2.57885e-05, max_abs: 6.073e-05}
      constraint: {rms: 4.66342e-05, max_abs: 0.000330133}
