import json
import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
HEADER = REPO / "include" / "reactive_grasp.h"


@pytest.fixture(scope="session")
def pinocchio_reference():
    """The Pinocchio FK/Jacobian reference: RG_PINOCCHIO_REFERENCE if set, else the repository's
    vendored copy (reference/README.md says where it comes from)."""
    path = Path(os.environ.get("RG_PINOCCHIO_REFERENCE", REPO / "reference" / "panda_kinematics_pinocchio.json"))
    with open(path) as f:
        return json.load(f)
