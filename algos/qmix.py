"""``vdn`` and ``qmix``: cooperative value decomposition on top of the same per-robot Q-networks.

The robots still act on their own observations with their own networks (decentralized
execution); training mixes their chosen action values into one team value -- a sum (VDN) or a
monotonic state-conditioned mixing network on the env's global ``state`` (QMIX) -- and regresses
it on the team reward (the mean of the robots' rewards) with ``QMixerLoss``.
"""

from __future__ import annotations

from dataclasses import dataclass

from tensordict.nn import TensorDictModule
from torchrl.modules import QMixer, VDNMixer
from torchrl.objectives.multiagent import QMixerLoss

from ..envs.keys import AGENT_ACTION, DONE, STATE, TERMINATED
from ..envs.schema import ConfigError, param
from .iql import ACTION_VALUE, CHOSEN_ACTION_VALUE, IQLConfig, ValueLearner

TEAM_VALUE = "chosen_action_value"
TEAM_REWARD = "reward"


@dataclass
class MixerConfig(IQLConfig):
    mixer: str = param("qmix", choices=("vdn", "qmix"))  # vdn (sum) | qmix (state-conditioned)
    mixing_embed_dim: int = param(32, ge=1, le=4096)  # QMIX mixing network width


class Mixer(ValueLearner):
    team_reward = True

    def __init__(self, cfg: MixerConfig, *args, **kwargs) -> None:
        self.needs_state = cfg.mixer == "qmix"
        if cfg.discounting != "epoch":
            raise ConfigError(f"algo.discounting: {cfg.discounting!r} needs per-robot rewards (iql, iql_shared); "
                              f"{cfg.mixer} trains on the team reward: use 'epoch'")
        if cfg.n_step_unit != "epoch":
            raise ConfigError(f"algo.n_step_unit: {cfg.n_step_unit!r} counts each robot's own decisions, which needs "
                              f"per-robot rewards (iql, iql_shared); {cfg.mixer} trains on the team reward: use 'epoch'")
        super().__init__(cfg, *args, **kwargs)

    def make_loss(self, action_spec, n_agents: int, state_size: int) -> QMixerLoss:
        if self.cfg.mixer == "vdn":
            mixer = TensorDictModule(VDNMixer(n_agents=n_agents, device="cpu"), in_keys=[CHOSEN_ACTION_VALUE], out_keys=[TEAM_VALUE])
        else:
            net = QMixer(state_shape=(state_size,), mixing_embed_dim=self.cfg.mixing_embed_dim, n_agents=n_agents, device="cpu")
            mixer = TensorDictModule(net, in_keys=[CHOSEN_ACTION_VALUE, STATE], out_keys=[TEAM_VALUE])
        loss = QMixerLoss(self.policy, mixer, delay_value=True, action_space=action_spec)
        loss.set_keys(
            action_value=ACTION_VALUE,
            local_value=CHOSEN_ACTION_VALUE,
            global_value=TEAM_VALUE,
            action=AGENT_ACTION,
            reward=TEAM_REWARD,
            done=DONE,
            terminated=TERMINATED,
        )
        return loss
