"""Errors a user can act on: each names the file, the key and the bad value."""


class DamperctlError(Exception):
    """Base class of the errors the command line reports without a traceback."""


class ConfigError(DamperctlError):
    def __init__(self, path, key, value, problem):
        self.path, self.key, self.value, self.problem = str(path), key, value, problem
        super().__init__(f"{path}: {key}: {problem} (got {value!r})")
