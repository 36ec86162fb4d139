"""Demonstration datasets in vild's native format (docs/datasets.md)."""
from . import _vild


def load(path):
    """Load and validate a dataset: a dict of NumPy arrays (observations, actions, next_observations, rewards,
    demonstrator, episode, step, terminated, truncated) with env_id, source, seed and the demonstrator table
    (a list of dicts: name, noise_type, noise_level, true_mean_return). FileNotFoundError when missing,
    ValueError naming the file, field and row when the data are bad."""
    return _vild.load_dataset(str(path))


def save(path, env_id, observations, actions, demonstrator, episode, terminated, truncated,
         next_observations=None, rewards=None, step=None, demonstrators=None, source="python"):
    """Validate (the loader's checks: shapes, finite values, contiguous ids, episode ends) and write a dataset,
    through a temporary file and a rename. ValueError names the field (and row) that is wrong."""
    _vild.save_dataset(str(path), env_id, observations, actions, demonstrator, episode, terminated, truncated,
                       next_observations, rewards, step, demonstrators, source)
