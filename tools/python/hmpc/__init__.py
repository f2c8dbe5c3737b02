"""hmpc from Python: plan, compare and inspect sampling-guided hybrid MPC queries.

The functions run the same code as the ``hmpc`` command-line tool and return
the same fields as its JSON files; trajectories, inputs, states and predicted
positions come as NumPy arrays (NumPy is imported when one is first asked for).

    >>> import hmpc
    >>> result = hmpc.plan("scenarios/u_shape.yaml", horizon=8)
    >>> result.status
    'reached'
    >>> result.trajectory.shape        # one row [t, x, y, z] per executed state
    (22, 4)

Scenario settings are overridden by keyword, with the command line's names and
rules (``warm_start="none"`` is ``--warm-start none``; ``hmpc.overridable()``
lists them). The interpreter lock is released while a query runs; Ctrl-C stops
a plan between two MPC steps with KeyboardInterrupt.
"""

import json as _json
import os as _os

from . import _hmpc

__all__ = [
    "Result",
    "Scenario",
    "ScenarioError",
    "compare",
    "export_step",
    "load_scenario",
    "model",
    "overridable",
    "plan",
    "solve_file",
]


class ScenarioError(ValueError):
    """A scenario file, dict or override breaks a rule of the format.

    ``str(error)`` is the located message the command-line tool prints; the
    parts are ``file`` (the file or source name; "" for an override), ``line``
    (1-based, 0 if none), ``key`` (the key path, e.g. "obstacles[1].max[2]", or
    the option, e.g. "--horizon") and ``rule`` (what is wrong, with the values).
    """

    def __init__(self, message, file="", line=0, key="", rule=""):
        super().__init__(message)
        self.file = file
        self.line = line
        self.key = key
        self.rule = rule


_hmpc._register_errors(ScenarioError)


class Scenario:
    """A validated scenario: a file or dict that passed every rule of the format."""

    def __init__(self, core):
        self._core = core

    @classmethod
    def from_dict(cls, data, name="<dict>", base_dir=""):
        """The scenario a YAML file with the content of ``data`` would give.

        ``name`` stands for the file in messages; a relative model path is
        resolved against ``base_dir`` ("" is the current directory).
        Raises ScenarioError as load_scenario() does (its line counts lines of
        the dict written out with one key per line).
        """
        if not isinstance(data, dict):
            raise TypeError("Scenario.from_dict: expected a dict, got " + type(data).__name__)
        try:
            text = _json.dumps(data, indent=1, allow_nan=False)
        except (TypeError, ValueError) as error:
            raise ScenarioError(
                f"{name}: cannot be written as a scenario: {error}", name, 0, "", str(error)
            ) from None
        return cls(_hmpc.load_scenario_text(text, name, base_dir))

    @property
    def name(self):
        return self._core.name

    @property
    def file(self):
        return self._core.file

    @property
    def warnings(self):
        """Things allowed but probably not meant, located like errors."""
        return list(self._core.warnings)

    @property
    def overrides(self):
        """The overrides applied, in order: (option, value) pairs."""
        return list(self._core.overrides)

    def config(self):
        """The effective settings (every default filled in): the result's ``config``."""
        return _json.loads(self._core.config_json())

    def with_overrides(self, **overrides):
        """A copy with the overrides applied (keywords as for plan())."""
        return Scenario(_hmpc.with_overrides(self._core, _override_pairs(overrides)))

    def __repr__(self):
        return f"hmpc.Scenario({self.name!r}, file={self.file!r})"


def load_scenario(path):
    """Loads and validates a scenario YAML file; raises ScenarioError naming the rule."""
    return Scenario(_hmpc.load_scenario(_os.fspath(path)))


def overridable():
    """The keyword names that plan(), compare() and export_step() accept as overrides."""
    return [option.replace("-", "_") for option in _hmpc.overridable_options()]


def _override_pairs(overrides):
    pairs = []
    for key, value in overrides.items():
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, (int, float)):
            text = repr(value)
        elif isinstance(value, str):
            text = value
        else:
            raise TypeError(f"override {key}: expected a bool, number or str, got "
                            f"{type(value).__name__}")
        pairs.append((key.replace("_", "-"), text))
    return pairs


def _scenario(scenario, overrides):
    if isinstance(scenario, Scenario):
        loaded = scenario
    elif isinstance(scenario, (str, bytes, _os.PathLike)):
        loaded = load_scenario(scenario)
    else:
        raise TypeError("expected an hmpc.Scenario or a path, got " + type(scenario).__name__)
    return loaded.with_overrides(**overrides) if overrides else loaded


def _numpy():
    try:
        import numpy
    except ImportError as error:
        raise ImportError("hmpc's arrays need NumPy (Debian: apt-get install python3-numpy)") \
            from error
    return numpy


class Result:
    """What ``hmpc plan --out`` writes, as attributes, with NumPy arrays.

    Every key of the result JSON is an attribute (``status``, ``message``,
    ``config``, ``guide``, ``steps``, ``trajectory``, ``verification``,
    ``totals``, ...); ``json`` is the whole object as plain Python values.
    Arrays (float64, made once, on first use):

    - ``trajectory``: (K+1, 4), a row [t, x, y, z] per executed state;
    - ``states``: (K+1, nx), the executed states x_0..x_K;
    - ``inputs``: (K, nu), the input applied at each step;
    - ``predicted_positions``: K arrays (N_k+1, 3), each step's predicted plan;
    - ``guide_waypoints``: (W, 3), the guide path.
    """

    def __init__(self, raw):
        self.json = raw["result"]
        self.safe = raw["safe"]
        self._states = raw["states"]
        self._arrays = {}

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        data = self.__dict__.get("json", {})
        if name in data:
            if name == "trajectory":
                return self._array("trajectory", lambda: data["trajectory"], (0, 4))
            return data[name]
        raise AttributeError(f"hmpc.Result has no field {name!r}; fields: "
                             f"{', '.join(sorted(data))}")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.json))

    def _array(self, key, rows, empty_shape):
        if key not in self._arrays:
            numpy = _numpy()
            values = rows()
            array = numpy.array(values, dtype=numpy.float64) if values else \
                numpy.zeros(empty_shape)
            array.setflags(write=False)
            self._arrays[key] = array
        return self._arrays[key]

    @property
    def reached(self):
        """The goal was reached, safely (no collision, nothing outside, no limit exceeded):
        what makes ``hmpc plan`` exit 0."""
        return self.json["status"] == "reached" and self.safe

    @property
    def states(self):
        width = len(self.json["config"]["state_names"])
        return self._array("states", lambda: self._states, (0, width))

    @property
    def inputs(self):
        width = len(self.json["config"]["input_names"])
        return self._array("inputs", lambda: [s["input"] for s in self.json["steps"]], (0, width))

    @property
    def predicted_positions(self):
        if "predicted_positions" not in self._arrays:
            numpy = _numpy()
            arrays = []
            for step in self.json["steps"]:
                points = step["predicted_positions"]
                array = numpy.array(points, dtype=numpy.float64) if points else numpy.zeros((0, 3))
                array.setflags(write=False)
                arrays.append(array)
            self._arrays["predicted_positions"] = arrays
        return self._arrays["predicted_positions"]

    @property
    def guide_waypoints(self):
        return self._array("guide_waypoints", lambda: self.json["guide"]["waypoints"], (0, 3))

    def to_json(self, indent=1):
        """The result file's text, as ``hmpc plan --out`` writes it (timings differ)."""
        return _json.dumps(self.json, indent=indent)

    def __repr__(self):
        return (f"hmpc.Result({self.json['scenario']!r}, status={self.json['status']!r}, "
                f"steps={len(self.json['steps'])})")


def plan(scenario, *, on_step=None, **overrides):
    """Plans a scenario (an hmpc.Scenario or a path) as ``hmpc plan`` does.

    ``on_step``, if given, is called after every MPC step with a dict (k,
    status, objective, nodes, qp_solves, solve_time_ms, state); an exception
    it raises stops the plan and propagates. Keyword overrides as the command
    line's (``horizon=10``, ``warm_start="none"``, ``limits="model"``).
    Raises ScenarioError on bad input. Returns a Result.
    """
    if on_step is not None and not callable(on_step):
        raise TypeError("on_step must be callable")
    core = _scenario(scenario, overrides)._core
    return Result(_hmpc.plan(core, on_step))


def compare(scenario, strategies=("none", "guide", "shift", "guide+shift"), budgets=(),
            **overrides):
    """Runs the closed loop under every warm-start strategy, as ``hmpc compare`` does.

    Returns the comparison JSON as a dict: objectives_agree, strategies (steps
    with their anytime traces, verification, totals) and budgets (each
    strategy again under every QP budget per step in ``budgets``).
    """
    if "warm_start" in overrides:
        raise TypeError("compare: warm_start is not an override here; the strategies are "
                        "the warm starts compared (as hmpc compare has no --warm-start)")
    if isinstance(strategies, str):
        strategies = strategies.split(",")
    core = _scenario(scenario, overrides)._core
    return _hmpc.compare(core, list(strategies), [int(b) for b in budgets])


def export_step(scenario, k, path, **overrides):
    """Writes the MIQP of MPC step ``k`` as QPS, as ``hmpc export --step k`` does.

    Returns a dict: path, step, variables, binaries, rows and the objective's
    constant. Raises ValueError if step k has no MIQP, RuntimeError if the
    closed loop stops before it, OSError if the file cannot be written.
    """
    core = _scenario(scenario, overrides)._core
    return _hmpc.export_step(core, int(k), _os.fspath(path))


def solve_file(path, node_limit=None, time_limit=0.0, fixed=False):
    """Solves an MIQP file (QPS) with hmpc's branch and bound, as ``hmpc solve --json``.

    Returns the dict of that line: status, objective, bound, nodes, qp_solves,
    qp_iterations, time_ms. Raises ValueError for a file that is not valid QPS.
    """
    limit = _hmpc.default_node_limit if node_limit is None else int(node_limit)
    return _hmpc.solve_file(_os.fspath(path), bool(fixed), limit, float(time_limit))


def model(name="r50", ts=1.0):
    """The model discretized by zero-order hold: (Ad, Bd, C) as float64 arrays.

    ``name`` is a built-in id (r50) or a model JSON file; ``ts`` the sample
    time in seconds.
    """
    numpy = _numpy()
    data = _hmpc.model(_os.fspath(name), float(ts))
    return tuple(numpy.array(data[key], dtype=numpy.float64) for key in ("Ad", "Bd", "C"))
