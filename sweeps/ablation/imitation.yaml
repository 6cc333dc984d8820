description: "Fig. 11: does the imitation reward help at all?"
variants:
  none: [ablation=none]
  no_imitation: [ablation=no_imitation]
