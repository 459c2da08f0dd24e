"""The SBL learner (pure: scenes in, rule rewrites out) and its faces (cli, repl, agent)."""
