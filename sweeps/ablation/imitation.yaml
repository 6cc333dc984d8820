description: "Fig. 11: does the imitation reward help at all?"
seeds: 2                     # a claim that something fails needs more than one seed
variants:
  none: [ablation=none]
  no_imitation: [ablation=no_imitation]
