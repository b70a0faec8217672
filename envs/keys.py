"""Every observation, action and TensorDict key name of the envs, declared once.

Plain strings and tuples (no torch) so the PettingZoo env, the TorchRL env, transforms, losses and
baselines all import the same names.
"""

GROUP = "agents"
OBSERVATION = "observation"
ACTION_MASK = "action_mask"
ACTION = "action"
REWARD = "reward"
DONE = "done"
TERMINATED = "terminated"
TRUNCATED = "truncated"
STATE = "state"
EVENTS = "events"
PRESENT = "present"  # which agent slots hold a robot (an env over several team sizes pads to the largest)
DEMONSTRATED = "demonstrated"  # training frames: the robot's action came from a demonstrator (arl/demonstration.py)

AGENT_OBSERVATION = (GROUP, OBSERVATION)
AGENT_ACTION_MASK = (GROUP, ACTION_MASK)
AGENT_ACTION = (GROUP, ACTION)
AGENT_REWARD = (GROUP, REWARD)
AGENT_DONE = (GROUP, DONE)
AGENT_TERMINATED = (GROUP, TERMINATED)
AGENT_TRUNCATED = (GROUP, TRUNCATED)
AGENT_PRESENT = (GROUP, PRESENT)
AGENT_DEMONSTRATED = (GROUP, DEMONSTRATED)


def event_key(name: str) -> tuple[str, str, str]:
    """TensorDict key of one per-robot event signal, e.g. ``("agents", "events", "energy")``."""
    return (GROUP, EVENTS, name)


REWARD_TERMS = "reward_terms"


def reward_term_key(name: str) -> tuple[str, str, str]:
    """TensorDict key where a reward transform records its term, e.g. ``("agents", "reward_terms", "collaboration")``."""
    return (GROUP, REWARD_TERMS, name)
