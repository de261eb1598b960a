"""The faces of the simulator: PettingZoo ``ParallelEnv`` and ``AECEnv`` (turns in each slot's
turn order) and SB3 ``VecEnv`` backends."""

from uavsb3.envs.aec import UAVAECEnv, aec_env
from uavsb3.envs.parallel import UAVParallelEnv, parallel_env
from uavsb3.envs.vec_env import UAVVecEnv, make_vec_env

__all__ = ["UAVAECEnv", "UAVParallelEnv", "UAVVecEnv", "aec_env", "make_vec_env",
           "parallel_env"]
