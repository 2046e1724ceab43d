# `.venv/bin/pre-commit install` once (pre-commit is in the dev extra), then every commit
# runs what `make lint` runs. Local hooks with the project's own venv
# (make setup), so nothing is downloaded and the versions are the dev extra's.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff (pyproject.toml [tool.ruff])
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types: [python]
      - id: mypy
        name: mypy (pyproject.toml [tool.mypy])
        entry: .venv/bin/mypy
        language: system
        types: [python]
        pass_filenames: false      # mypy checks the configured files as a whole
