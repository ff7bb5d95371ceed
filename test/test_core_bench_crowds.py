"""mbcbf.bench's building crowds time what their names say: with "lanes" the building profile's C_E is empty (no
pose in the corridor is safe to stand in), so its row times fallback 5, the slowest path; with "beside" the
profile's C_E holds the robot and the steps are QP steps."""
import collections

import pytest

from mbcbf import BackupFilter, FilterConfig
from mbcbf.bench import BUILDING_PROFILE, building, building_trajectory, timed_steps
from mbcbf.config import DEFAULT_FILTER_CONFIG, repo_path
from mbcbf.reasons import Fallback


@pytest.fixture(scope="module")
def profile():
    return BackupFilter(FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path(*BUILDING_PROFILE)))


def _paths(filt, crowd, n=300):
    paths = collections.Counter()
    timed_steps(filt, building_trajectory(filt, 0.05, n=n, crowd=crowd), paths)
    return paths


def test_the_lanes_crowd_leaves_the_profile_no_backup_set(profile):
    paths = _paths(profile, "lanes")
    assert paths[Fallback.BEST_FLOW.value] >= 0.9 * sum(paths.values()), paths


def test_the_beside_crowd_keeps_the_robot_in_the_profiles_backup_sets(profile):
    paths = _paths(profile, "beside")
    assert paths[Fallback.BEST_FLOW.value] == 0 and paths[Fallback.RECOVER.value] == 0, paths
    assert paths["QP"] + paths[Fallback.OTHER_BACKUP.value] >= 0.95 * sum(paths.values()), paths


def test_both_crowds_have_the_40_walls_and_5_people_and_a_typo_is_refused():
    for crowd in ("lanes", "beside"):
        walls, people = building(0.05, crowd)
        assert (len(walls), len(people)) == (40, 5)
    with pytest.raises(ValueError, match="crowd"):
        building(0.05, "lane")
