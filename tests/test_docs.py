"""The README's Python example runs as written."""

from __future__ import annotations

import re
from pathlib import Path


def test_readme_python_example_runs():
    text = (Path(__file__).parents[1] / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})


def test_readme_training_table_matches_the_configs():
    """The README's per-task stroke penalty weights and PPO timesteps are the configs'."""
    import yaml

    root = Path(__file__).parents[1]
    text = (root / "README.md").read_text()
    rows = dict((m.group(1), (float(m.group(2)), int(m.group(3).replace(",", ""))))
                for m in re.finditer(r"^\| (\w+) \| ([\d.]+) \| ([\d,]+) \|$", text, re.M))
    configs = sorted((root / "configs" / "train").glob("*.yaml"))
    assert configs and set(rows) == {c.stem for c in configs}
    for c in configs:
        cfg = yaml.safe_load(c.read_text())
        want = (float(cfg["env_kwargs"]["stroke_penalty_weight"]),
                int(cfg["algos"]["ppo"]["timesteps"]))
        assert rows[c.stem] == want, (c.stem, rows[c.stem], want)
