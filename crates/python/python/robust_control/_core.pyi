"""Type stubs of the native core (``crates/python/src/lib.rs``). The public interface is the
Python package; these are the calls it makes."""

from os import PathLike
from pathlib import Path
from typing import List, Optional, Sequence, Tuple, Union

class Env:
    def __init__(
        self,
        profile: str,
        other_vehicles: str,
        incoming_destination: Optional[int],
        duration: int,
        vehicles_count: int,
        features: Sequence[str],
        features_range: Optional[Sequence[Tuple[str, float, float]]],
        absolute: bool,
        normalize: bool,
        clip: bool,
        see_behind: bool,
        collision_reward: float,
        high_speed_reward: float,
        lane_change_reward: float,
        normalize_reward: bool,
        screen_width: int,
        screen_height: int,
        centering_position: Tuple[float, float],
        scaling: float,
    ) -> None: ...
    @property
    def observation_shape(self) -> Tuple[int, int]: ...
    @property
    def screen_shape(self) -> Tuple[int, int]: ...
    @property
    def is_over(self) -> bool: ...
    def reset(self, seed: int) -> bytes: ...
    def reset_recording(self, path: Union[str, PathLike]) -> bytes: ...
    def step(self, action: int) -> Tuple[bytes, float, bool, bool, float, bool, int, bool, float, bool, bool]: ...
    def info(self, action: int) -> Tuple[float, bool, bool, float, bool, bool]: ...
    def available_actions(self) -> List[int]: ...
    def render(self) -> bytes: ...
    def clone(self) -> "Env": ...
    def vehicles(self) -> List[Tuple[float, float, float, float, bool]]: ...
    def predict(self, horizon: float, predictor: str, actions: Sequence[int]) -> Tuple[bytes, bytes, int, int]: ...

class Planner:
    def __init__(
        self,
        planner: str,
        models: str,
        budget: int,
        gamma: float,
        budget_unit: str,
        seed: int,
        refine_rounds: Optional[int] = None,
        refine_pieces: Optional[int] = None,
    ) -> None: ...
    def plan(self, env: Env) -> Tuple[int, List[int], float, int]: ...

def run_experiment(
    config: str,
    out: Union[str, PathLike],
    episodes: Optional[int] = None,
    seed: Optional[int] = None,
    profile: Optional[str] = None,
    threads: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
) -> Tuple[str, Path]: ...
def merge(inputs: Sequence[Union[str, PathLike]], out: Union[str, PathLike]) -> str: ...
def builtin_configs() -> List[str]: ...
