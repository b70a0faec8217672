"""One validation episode of a checkpoint, traced (results/generalist/selection/credit.md):

    python results/generalist/selection/credit/diagnosis/trace.py CHECKPOINT SCENARIO EPISODE

plays episode EPISODE of scenario SCENARIO of the training-time validation set (train.eval_seed
10000, the draw of benchmarks/validate_checkpoints.py) and prints how the episode ended, the last
decisions, and the tasks each heavy carrier took in order (H: a block only heavy carriers can
lift, l: a light one; @ the time it took it)."""
import sys
import numpy as np
from pathlib import Path
from arl.envs.core import EnvCore
from arl.envs.codes import STATUS_NAMES, BlockState
from arl.envs.scenarios import load_scenario_distribution
from arl.evaluation import episode_seeds, policy_seed
from arl.algos.base import decision_context
from arl.registry import make_policy
sys.path.insert(0, "benchmarks")
from validate_checkpoints import checkpoint_site

path, j, ep = Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
_, like = checkpoint_site(path)
site_cfg = load_scenario_distribution("generalist").sample(np.random.default_rng([10000, j]), like=like)
core = EnvCore(site_cfg)
policy = make_policy("iql", None, checkpoint=path, site=site_cfg)
seed = episode_seeds(10000, 4)[ep]
tr = core.reset(seed); policy.reset(policy_seed(seed))
log = []
while not (tr.terminated or tr.truncated):
    ctx = decision_context(core.site, tr, policy.needs_errands)
    a = policy.act(ctx)
    st = core.site.state
    log.append((core.site.time, st.task.copy(), a.copy(), ctx.needs_decision.copy(), ctx.action_mask.copy(), st.block_state.copy()))
    tr = core.step(a)
st = core.site.state
print("end time", round(core.site.time, 1), "statuses", [STATUS_NAMES[s] for s in st.status], "tasks", st.task.tolist())
holders = np.flatnonzero(st.task >= 0)
blk = st.task[holders]
print("holders", holders, "blocks", blk, "mass", st.block_mass[blk], "payload", st.payload_limit)
# the last six decision epochs: who decides, what they choose
acts = core.site.actions
for t, task, a, need, mask, bs in log[-6:]:
    print(f"t={t:.1f} deciding={np.flatnonzero(need).tolist()} actions={a[need].tolist()} legal_tasks={[int(mask[i,:acts.k].sum()) for i in np.flatnonzero(need)]} open={int((bs == BlockState.OPEN).sum())}")
heavy = np.flatnonzero(st.payload_limit > st.payload_limit.min())
light_blocks = st.block_mass <= st.payload_limit.min()
print("heavy robots", heavy.tolist(), "heavy blocks", int((~light_blocks).sum()), "of", len(light_blocks))
for r in heavy:
    seq, prev = [], -1
    for t, task, *_ in log:
        if task[r] >= 0 and task[r] != prev:
            seq.append(("H" if not light_blocks[task[r]] else "l") + f"@{t:.0f}")
        prev = task[r]
    print(" robot", r, " ".join(seq))
