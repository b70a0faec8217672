# Shared settings of every DQN-based learner (iql, iql_shared, vdn, qmix): the fields of IQLConfig
# in algos/iql.py. Each configs/algo/<learner>.yaml lists this file in its defaults and overrides
# only what differs; share_params (iql vs iql_shared) and mixer (vdn vs qmix) are set by the
# algorithm registry (arl/registry.py), not here.
depth: 2  # hidden layers
num_cells: 128  # units per hidden layer
lr: 0.001  # Adam learning rate
gamma: 0.95  # discount per decision epoch, or per simulated second with discounting: time
discounting: epoch  # epoch | time (the semi-MDP discount gamma ** step seconds)
double_dqn: true  # select the next action with the online network
target_update: soft  # soft | hard target updates
tau: 0.01  # soft target update rate
hard_period: 250  # updates between hard copies
eps_init: 1.0  # initial exploration rate
eps_end: 0.05  # final exploration rate
eps_frames: 20000  # frames to anneal over
batch_size: 256  # transitions per update
buffer_size: 50000  # replay capacity
updates_per_batch: 8  # updates per collected batch
max_grad_norm: 10.0  # gradient clipping
nets: robot  # robot: the networks above | class: one set of them per robot class (standard, heavy carrier), told by the robot's relative speed in its observation (needs env.obs.use_classes and env.fleet.heavy_speed < 0.999 x env.robot.max_speed)
encoder: mlp  # mlp: over the flat observation | slots: one encoder shared by the K task slots | attention: slots + self-attention over them (algos/encoders.py)
n_step: 1  # steps (of n_step_unit) a target sums rewards over before it bootstraps (algos/returns.py)
n_step_unit: epoch  # epoch: the site's decision epochs | decision: the robot's own decisions (iql, iql_shared)
demo_weight: 0.0  # weight of DQfD's large-margin loss on demonstrated decisions (with train.demonstrator; arl/demonstration.py); 0 = none
demo_margin: 0.1  # how far the demonstrated action's value must lead every other legal action's
