# INS attitude noise: roll, pitch and yaw noise together from 0.01 to 1 degree (the paper's
# CGI-430 class: about 0.3 deg). Question: how much of stage 3's error is the INS's, and which
# estimator uses the attitude best?
# Everything else: the paper scenario (scenarios/paper.yaml).
name: sweep_ins_noise
description: INS attitude noise 0.01 to 1 degree
trials: 200
seed: 105
estimators:
  intrinsic: [paper_ls, ml]
  inter_sensor: [paper_lm, kabsch]
  ins: [plane_normal, dot_product, wahba, wahba_known_field]
pipelines:
  - {label: paper, intrinsic: paper_ls, inter_sensor: paper_lm, ins: plane_normal}
  - {label: ml+kabsch+wahba, intrinsic: ml, inter_sensor: kabsch, ins: wahba}
sweep:
  mode: zip
  axes:
    - {key: ins.roll_noise_deg, values: [0.01, 0.03, 0.1, 0.3, 1]}
    - {key: ins.pitch_noise_deg, values: [0.01, 0.03, 0.1, 0.3, 1]}
    - {key: ins.yaw_noise_deg, values: [0.01, 0.03, 0.1, 0.3, 1]}
