import sys, numpy as np, torch as th
th.set_num_threads(1)
from gymnasium import spaces
import uavsb3
from uavsb3.policies import DualEnergyCnnLstmPolicy
from uavsb3.warm_start import collect
from uavsb3.schedulers.policy import masked_logits
cfg = uavsb3.ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0)
obs_space = spaces.Box(0.0, 1.0, (4, 9, 9), np.float32)
pol = DualEnergyCnnLstmPolicy(obs_space, spaces.Discrete(11), lambda _: 1e-3, features_extractor_kwargs=dict(branch_inputs="all"))
pol.load_state_dict(th.load(sys.argv[1]))
d = collect(pol, "epg", cfg, [777], 1.0, 50)
obs = th.as_tensor(d.obs.astype(np.float32)).reshape(-1, 4, 9, 9)
st = (th.as_tensor(d.states[0]), th.as_tensor(d.states[1]))
with th.no_grad():
    dist, _ = pol.get_distribution(obs, st, th.zeros(len(obs)))
    lg = masked_logits(dist.distribution.logits, d.masks.reshape(-1, 11)).numpy()
pred = lg.argmax(1); lab = d.labels.ravel()
bat = d.obs[:, :, 3, 4, 4].astype(np.float32).ravel()
print("acc", (pred == lab).mean())
for a in range(11):
    m = lab == a
    if m.sum(): print("label", a, "n", m.sum(), "acc", (pred[m] == a).mean().round(3), "pred dist", np.bincount(pred[m], minlength=11))
for lo, hi in [(0, .1), (.1, .3), (.3, .6), (.6, 1.01)]:
    m = (bat >= lo) & (bat < hi)
    print("battery", lo, hi, "n", m.sum(), "acc", (pred[m] == lab[m]).mean().round(3), "labels", np.bincount(lab[m], minlength=11)[:4], "preds", np.bincount(pred[m], minlength=11)[:4])
