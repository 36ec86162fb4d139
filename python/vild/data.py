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


def import_file(format, env, inputs, out=None, id_key="", strict=False, obs_keys=(), group_by=(),
                single_demonstrator=False, realign=False, delimiter=","):
    """`vild data import` from Python: format is vild-h5 (inputs: one file per demonstrator), d4rl, robomimic,
    minari or csv (one input). Returns the imported dataset as load() does, with "warnings", "dropped_rows" and
    "dropped_episodes"; writes it to `out` when given (atomically). Options as docs/datasets.md describes them."""
    if isinstance(inputs, (str, bytes)) or hasattr(inputs, "__fspath__"):
        inputs = [inputs]
    return _vild.import_dataset(format, env, [str(p) for p in inputs], str(out or ""), id_key, strict,
                                list(obs_keys), list(group_by), single_demonstrator, realign, delimiter)
