shoulder: {lower: !degrees -170, upper: !degrees 170}
elbow: {lower: !radians -2.5, upper: 2.5}
lengths:
  upper: !millimeters 425
  fore: 0.39225
offsets: [0.089, 0.136, -0.12]
