# The recipe (ppo=stable) for conditioned training (style=range, command=range): the same, with the
# action std's ceiling and the learning rate halving every 2 M samples instead of 1 M. With many
# styles and commands to learn, the 1 M schedule narrowed the std before the policy tracked the
# commands, and its velocity error stopped falling at ~0.19 m/s; with 2 M it fell to 0.09 m/s on the
# grid by 6.3 M samples (docs/research/conditioning.md, "Status").
defaults:
  - stable
  - _self_

name: conditioned
learning_rate_half_life: 2000000
std_half_life: 2000000
