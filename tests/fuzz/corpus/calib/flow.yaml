%YAML:1.0
camera_matrix: {rows: 3, cols: 3, dt: d, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}
D: {rows: 4, cols: 1, data: [0.1, -0.02, 0, 0]}
