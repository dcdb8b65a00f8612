"""Type stubs of the compiled extension (`python/src/lib.rs`)."""

from typing import Any, Dict, List, Optional

import numpy as np

class MechError(Exception):
    code: str
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    hints: List[str]

class Run:
    t: np.ndarray
    states: np.ndarray
    names: List[str]
    stop: str
    t_reached: float
    stats: Dict[str, Any]

class Model:
    def __init__(self, source: str, name: str = "<model>") -> None: ...
    @staticmethod
    def from_file(path: str) -> "Model": ...
    @property
    def coordinates(self) -> List[str]: ...
    @property
    def parameters(self) -> Dict[str, float]: ...
    @property
    def last_run(self) -> Optional[Run]: ...
    def set(self, name: str, value: float) -> None: ...
    def eom(self) -> Dict[str, Any]: ...
    def equilibria(self) -> Dict[str, Any]: ...
    def modes(self, number: Optional[int] = None) -> Dict[str, Any]: ...
    def linearize(self, number: Optional[int] = None, at: Optional[Dict[str, float]] = None) -> Dict[str, Any]: ...
    def simulate(
        self,
        t_end: float,
        method: Optional[str] = None,
        rtol: float = 1e-9,
        atol: float = 1e-9,
        dt: Optional[float] = None,
        params: Optional[Dict[str, float]] = None,
        init: Optional[Dict[str, float]] = None,
    ) -> Run: ...

def run_script(source: str, name: str = "<cell>", values: Optional[Dict[str, float]] = None) -> Dict[str, List[str]]: ...
