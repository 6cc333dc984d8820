description: "Fig. 11: is normalizing the imitation reward (eq. 3) needed?"
variants:
  none: [ablation=none]
  unnormalized: [ablation=unnormalized]
