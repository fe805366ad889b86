"""Parse relkin's exported domains with real PDDL readers (tests/ppddl_interop.rs).

usage: parse_domains.py PPDDL_FILE FOND_FILE [PPDDL_FILE FOND_FILE ...]

* PPDDL_FILE is read with pddlgym's PDDLDomainParser (PPDDL's probabilistic
  effects; operators as actions, no pddlgym-specific `(:actions ...)` block);
* FOND_FILE (the same domain with `oneof` effects) is read with the `pddl`
  package, which has no PPDDL grammar but checks names, arities,
  requirements, parameters, preconditions and non-deterministic effects.

Prints one JSON line per pair with the operator counts; any parse failure
raises (non-zero exit status) after naming the file.
"""

import json
import sys
import warnings

warnings.filterwarnings("ignore")


def main() -> None:
    from pddlgym.parser import PDDLDomainParser
    import pddl

    files = sys.argv[1:]
    for ppddl_file, fond_file in zip(files[0::2], files[1::2]):
        try:
            gym = PDDLDomainParser(
                ppddl_file, expect_action_preds=False, operators_as_actions=True
            )
        except Exception:
            print(f"pddlgym rejects {ppddl_file}", file=sys.stderr)
            raise
        try:
            dom = pddl.parse_domain(fond_file)
        except Exception:
            print(f"pddl rejects {fond_file}", file=sys.stderr)
            raise
        print(
            json.dumps(
                {
                    "file": ppddl_file,
                    "pddlgym_operators": len(gym.operators),
                    "pddl_actions": len(dom.actions),
                    "pddl_predicates": len(dom.predicates),
                }
            )
        )


if __name__ == "__main__":
    main()
