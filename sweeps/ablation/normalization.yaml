description: "Fig. 11: is normalizing the imitation reward (eq. 3) needed?"
seeds: 2                     # a claim that something fails needs more than one seed
variants:
  none: [ablation=none]
  unnormalized: [ablation=unnormalized]
