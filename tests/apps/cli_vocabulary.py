#!/usr/bin/env python3
"""Runs every oe3d command and sub-command with --help and checks that the command line speaks
one language (README, "Using the command line"):

  - every --help exits 0; the long jobs' (evaluate, sweep, sweep-summary, report, scene) show an
    example, and every option with a value there shows its default unless it has none;
  - every agent parameter is spelled --<field with dashes> of the field names the library and a
    memory record (`oe3d init --json` prints them), with one help line, the same in every
    command; init takes every field, evaluate and scene teach every field but the three they
    define themselves (--method, --seed, --threads);
  - no option is a near miss of a field's spelling (--support-angle for --support-angle-cos,
    --keypoints for --keypoint-mode, --method-seed for --seed);
  - an option name used by several commands takes a value in all or in none (--json is a flag
    everywhere); --seed is "the seed of every random choice" everywhere.

Usage: cli_vocabulary.py OE3D_PROGRAM
"""
import json
import os
import re
import subprocess
import sys
import tempfile

OE3D = sys.argv[1]
errors = []


def fail(message):
    errors.append(message)


def run(args):
    result = subprocess.run([OE3D] + args, capture_output=True, text=True)
    return result.returncode, result.stdout, result.stderr


def section(text, title):
    """The indented first words of the lines of section `title:` of a help text."""
    names, inside = [], False
    for line in text.splitlines():
        if line.strip() == title + ":":
            inside = True
            continue
        if inside:
            if not line.startswith("  "):
                if line.strip():
                    break
                continue
            names.append(line.split()[0])
    return names


def options(text):
    """{--name: (takes_value, default_shown, help, group)} of a help text."""
    found, group = {}, "Options"
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line and not line.startswith(" ") and line.endswith(":"):
            group = line[:-1]
            continue
        m = re.match(r"^ +((?:-\w,)?--[a-z0-9][a-z0-9-]*)(.*)$", line)
        if not m:
            continue
        name = m.group(1).split(",")[-1]
        rest = m.group(2).strip()
        kind = None
        t = re.match(r"^([A-Z][A-Z_:]*(?:=\S*)?)(?:\s+(.*))?$", rest)
        if t:
            kind, rest = t.group(1), (t.group(2) or "")
        # CLI11 notes (Excludes: --x, Needs: --y) come before the help text.
        rest = re.sub(r"^(?:(?:Excludes|Needs):(?: --[a-z0-9-]+)+\s*)+", "", rest).strip()
        description = rest
        if not description and i + 1 < len(lines):
            description = lines[i + 1].strip()
        takes_value = bool(kind) and kind.split("=")[0].isupper()
        default_shown = bool(kind) and "=" in kind
        found[name] = (takes_value, default_shown, (description or "").strip(), group)
    return found


def tokens(name):
    words = name.lstrip("-").replace("_", "-").split("-")
    return [w[:-1] if w.endswith("s") and len(w) > 3 else w for w in words]


# 1. Every command and sub-command, and its --help.
code, top, _ = run(["--help"])
if code != 0:
    fail("oe3d --help exits %d" % code)
helps = {}
for command in section(top, "Subcommands"):
    code, text, err = run([command, "--help"])
    if code != 0:
        fail("oe3d %s --help exits %d: %s" % (command, code, err.strip()))
    subs = section(text, "Subcommands")
    helps[command] = text
    for sub in subs:
        code, sub_text, err = run([command, sub, "--help"])
        if code != 0:
            fail("oe3d %s %s --help exits %d: %s" % (command, sub, code, err.strip()))
        helps[command + " " + sub] = sub_text
leaves = {name: text for name, text in helps.items()
          if not section(text, "Subcommands")}
parsed = {name: options(text) for name, text in leaves.items()}
for expected in ["init", "evaluate crossval", "evaluate open-ended", "features", "sweep",
                 "scene teach", "report"]:
    if expected not in parsed:
        fail("no command '%s' in oe3d --help" % expected)

# 2. The field names, as a memory records them.
with tempfile.TemporaryDirectory() as tmp:
    code, out, err = run(["init", os.path.join(tmp, "m.oe3d"), "--method", "race", "--json"])
    if code != 0:
        sys.exit("oe3d init --json failed: " + err)
    fields = list(json.loads(out)["params"].keys())
kebab = {"--" + f.replace("_", "-"): f for f in fields}

# 3. One spelling and one help line per agent parameter.
own = {"--method", "--seed", "--threads"}
required = {"init": set(kebab), "evaluate crossval": set(kebab) - own,
            "evaluate open-ended": set(kebab) - own, "scene teach": set(kebab) - own}
for command, names in required.items():
    have = set(parsed.get(command, {}))
    for name in sorted(names - have):
        fail("%s: no option %s (agent parameter %s)" % (command, name, kebab[name]))
    for name in sorted(own & set(kebab)):
        if command != "init" and name not in have:
            fail("%s: no option %s" % (command, name))
help_of = {}
for command, opts in parsed.items():
    for name, (takes_value, _, description, group) in opts.items():
        if name in kebab and group == "Agent parameters":
            if not takes_value:
                fail("%s: agent parameter %s takes no value" % (command, name))
            help_of.setdefault(name, {}).setdefault(description, []).append(command)
for name, variants in sorted(help_of.items()):
    if len(variants) > 1:
        fail("%s has different help in different commands: %s" % (name, variants))
    for description in variants:
        if "(default " not in description:
            fail("%s: help shows no default: %s" % (name, description))
if "features" in parsed:
    feature_params = [n for n in parsed["features"] if n in kebab]
    if len(feature_params) < 5:
        fail("features: only %s of the agent's parameters" % feature_params)

# 4. No near misses of a field's spelling.
allowed = {"--image": "an output PNG, not image_width", "--methods": "a list of --method",
           "--seed-resolution": "the supervoxel seed grid of scene segmentation, not a random seed"}
for command, opts in parsed.items():
    for name in opts:
        if name in kebab or name in allowed:
            continue
        t = tokens(name)
        for field_name in kebab:
            f = tokens(field_name)
            n = min(len(t), len(f))
            if t[:n] == f[:n]:
                fail("%s: %s looks like a misspelling of %s" % (command, name, field_name))

# 5. One meaning per shared option name.
kinds = {}
for command, opts in parsed.items():
    for name, (takes_value, _, description, _) in opts.items():
        kinds.setdefault(name, {}).setdefault(takes_value, []).append(command)
        if name == "--seed" and not description.lower().startswith("seed of every random choice"):
            fail("%s: --seed is not 'the seed of every random choice': %s" % (command, description))
for name, by_kind in sorted(kinds.items()):
    if len(by_kind) > 1:
        fail("%s takes a value in %s but not in %s" % (name, by_kind.get(True), by_kind.get(False)))
for command, opts in parsed.items():
    if "--json" in opts and opts["--json"][0]:
        fail("%s: --json takes a value (it is a flag everywhere)" % command)

# 6. The long jobs' help: an example and the defaults.
long_jobs = [n for n in helps if n.split()[0] in ("evaluate", "sweep", "sweep-summary", "report",
                                                  "scene")]
no_default = {"--out", "--methods", "--cache", "--image", "--labels", "--pool", "--up",
              "--grid", "--method", "--help"}
for name in long_jobs:
    if "Example:" not in helps[name]:
        fail("oe3d %s --help shows no example" % name)
    for option, (takes_value, default_shown, description, group) in parsed.get(name, {}).items():
        if (takes_value and not default_shown and option not in no_default
                and group != "Agent parameters" and "REQUIRED" not in description):
            fail("oe3d %s --help: %s shows no default" % (name, option))

if errors:
    print("\n".join("FAIL: " + e for e in errors))
    sys.exit(1)
print("%d commands, %d agent parameters: one spelling, one meaning" % (len(parsed), len(fields)))
