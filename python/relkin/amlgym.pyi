from typing import Any, Optional, Sequence

from . import LearnReport

class RelkinLearner:
    method: str
    learn_options: dict[str, Any]
    report: Optional[LearnReport]
    def __init__(self, method: str = "conservative", **learn_options: Any) -> None: ...
    def learn(self, domain_path: str, trajectory_paths: Sequence[str]) -> str: ...
