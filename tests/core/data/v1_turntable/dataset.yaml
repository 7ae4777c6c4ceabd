# A version-1 dataset as the first format defined it (core/dataset_format.md): read by every
# later version unchanged (tests/core/test_dataset_io.cpp).
format: mgtcal-dataset
version: 1
sensor_positions_array_m:
  - [0.25, 0, 0]
  - [0, 0.25, 0]
  - [-0.25, 0, 0]
  - [0, -0.25, 0]
experiments:
  - name: intrinsic
    kind: intrinsic
  - name: ins_z
    kind: ins_alignment
    file: ins_z.csv
has_truth: false
