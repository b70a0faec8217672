# QMIX: per-robot DQNs trained through a monotonic mixing network on the global state (algos/qmix.py).
name: qmix
share_params: false  # one network for all robots (iql_shared) instead of one each
depth: 2  # hidden layers
num_cells: 128  # units per hidden layer
lr: 0.001  # Adam learning rate
gamma: 0.95  # discount per decision epoch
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
mixer: qmix  # vdn (sum) | qmix (state-conditioned)
mixing_embed_dim: 32  # QMIX mixing network width
