"""The faces of the simulator: PettingZoo ``ParallelEnv`` and SB3 ``VecEnv`` backends."""

from uavsb3.envs.parallel import UAVParallelEnv, parallel_env
from uavsb3.envs.vec_env import UAVVecEnv, make_vec_env

__all__ = ["UAVParallelEnv", "UAVVecEnv", "make_vec_env", "parallel_env"]
