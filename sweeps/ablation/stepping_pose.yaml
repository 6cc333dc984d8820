description: "Sec. IV-A: does a stepping pose at reset (first swing foot behind) speed up learning?"
seeds: 2                     # a claim about learning speed needs more than one seed
variants:
  none: [ablation=none]
  # 0.15 rad of hip pitch each way puts the feet 0.26 m apart: one step of the paper's gait at
  # 0.6 m/s (v T / 2 = 0.25 m). The paper gives no value.
  stepping_pose: [task.stepping_pose=0.15]
