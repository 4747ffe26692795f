"""Which agent runs and with which parameters."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from sernav.config import StrictModel

AgentName = Literal["frontier", "vlfm", "apexnav", "sernav"]
Variant = Literal[
    "full", "no_activation", "no_similar_inhibition", "no_failed_access", "no_multilabel"
]


class AgentConfig(StrictModel):
    """Which agent runs and the parameters it is given (paper defaults)."""

    name: AgentName = "sernav"
    #: SER-Nav ablation (paper Table 2); ignored by the baselines.
    variant: Variant = "full"
    #: SER-Nav relation source: "default", "random:SEED" or a relation-set YAML path.
    relations: str = "default"
    #: SER-Nav propagation radius R (m) and commitment threshold theta (paper defaults).
    radius: float = Field(default=2.3, gt=0.0)
    theta: float = Field(default=0.45, ge=0.0, le=1.0)
