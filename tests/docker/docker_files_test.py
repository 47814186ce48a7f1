#!/usr/bin/env python3
"""Checks of docker/Dockerfile and docker/compose.yaml that need no Docker engine.

  runtime SOURCE_DIR SERVER CLIENT  the runtime stage installs a package for
      every library the two executables load, runs as a user other than
      root, and holds the build stage's install tree (with the web viewer);
  compose SOURCE_DIR                the compose file is valid to `docker compose
      config` or `docker-compose config`; exits 77 (skipped) without either.
"""
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

SKIPPED = 77
# The image is built with -DMCVR_WINDOW=OFF: a client built here with its
# window links these, the image's does not.
WINDOW_PACKAGES = {"libglfw3", "libopengl0"}


def stages(dockerfile):
    """The Dockerfile's instructions, continuation lines joined, by stage name."""
    text = re.sub(r"\\\n", " ", dockerfile.read_text())
    result, name = {}, None
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        word, _, rest = line.partition(" ")
        if word.upper() == "FROM":
            name = rest.split()[-1]
            result[name] = []
        elif name:
            result[name].append((word.upper(), rest.strip()))
    return result


def apt_installed(instructions):
    """Packages named after `apt-get install` in the stage's RUN lines."""
    names = set()
    for word, rest in instructions:
        if word != "RUN":
            continue
        for command in re.split(r"&&|;", rest):
            args = shlex.split(command)
            if args[:2] == ["apt-get", "install"]:
                names.update(a for a in args[2:] if not a.startswith("-"))
    return names


def owners(library_paths):
    """The package holding each library path, as dpkg knows it (one query)."""
    # Merged /usr: a library ldd finds under /lib may be registered under /usr/lib.
    spellings = {p: {p, re.sub(r"^/lib/", "/usr/lib/", p), re.sub(r"^/usr/lib/", "/lib/", p)}
                 for p in library_paths}
    query = sorted(set().union(*spellings.values())) if spellings else []
    found = subprocess.run(["dpkg", "-S"] + query, capture_output=True, text=True)
    by_path = {}
    for line in found.stdout.splitlines():
        package, _, path = line.partition(": ")
        by_path[path.strip()] = package.split(":")[0]
    return {p: next((by_path[s] for s in names if s in by_path), None)
            for p, names in spellings.items()}


def needed_libraries(executable):
    """The libraries the executable names (DT_NEEDED), resolved as ldd does."""
    elf = subprocess.run(["readelf", "-d", executable], capture_output=True, text=True, check=True)
    needed = re.findall(r"\(NEEDED\).*\[(.+)\]", elf.stdout)
    ldd = subprocess.run(["ldd", executable], capture_output=True, text=True, check=True)
    paths = dict(re.findall(r"^\s*(\S+) => (\S+)", ldd.stdout, re.M))
    return {name: paths.get(name) for name in needed}


def installed_packages():
    """Every installed package's priority and the packages it depends on."""
    q = subprocess.run(["dpkg-query", "-W", "-f=${Package}\t${Priority}\t${Depends}, ${Pre-Depends}\n"],
                       capture_output=True, text=True, check=True)
    packages = {}
    for line in q.stdout.splitlines():
        name, priority, depends = line.split("\t")
        firsts = (alternative.split("|")[0].strip() for alternative in depends.split(","))
        packages[name] = (priority, [d.split()[0].split(":")[0] for d in firsts if d])
    return packages


def depends_closure(packages, roots):
    """Packages reachable from `roots` through Depends and Pre-Depends."""
    seen, todo = set(), list(roots)
    while todo:
        p = todo.pop()
        if p not in seen:
            seen.add(p)
            todo.extend(packages.get(p, ("", []))[1])
    return seen


def base_packages(packages):
    """What debian:12-slim holds: the required packages and apt with its dependencies."""
    required = [name for name, (priority, _) in packages.items() if priority == "required"]
    return depends_closure(packages, required + ["apt"])


def check_runtime(source_dir, executables):
    stage = stages(source_dir / "docker" / "Dockerfile")
    runtime, build = stage.get("runtime"), stage.get("build")
    failures = []
    if runtime is None or build is None:
        return ["docker/Dockerfile: expected stages named 'build' and 'runtime'"]
    packages = installed_packages()
    present = base_packages(packages) | depends_closure(packages, apt_installed(runtime))
    for executable in executables:
        needed = needed_libraries(executable)
        package_of = owners([path for path in needed.values() if path])
        for name, path in needed.items():
            package = package_of.get(path)
            if package in WINDOW_PACKAGES and executable.name == "mcvr-client":
                continue
            if package is None:
                failures.append(f"{executable.name} needs {name}, which no Debian package holds")
            elif package not in present:
                failures.append(f"{executable.name} needs {name} from the package {package}, "
                                "which the runtime stage does not install: add it to its "
                                "apt-get install line")
    users = [rest for word, rest in runtime if word == "USER"]
    if not users or users[-1].split(":")[0] in ("root", "0"):
        failures.append("the runtime stage runs as root: end it with USER mcvr (or another user)")
    prefixes = re.findall(r"cmake --install \S+ --prefix (\S+)",
                          " ".join(rest for word, rest in build if word == "RUN"))
    copies = [rest.split()[1:] for word, rest in runtime
              if word == "COPY" and rest.startswith("--from=build")]
    if not prefixes:
        failures.append("the build stage does not `cmake --install` its build into a prefix")
    elif [prefixes[0].rstrip("/") + "/", "/usr/local/"] not in copies:
        failures.append(f"the runtime stage does not copy the install tree {prefixes[0]} to "
                        "/usr/local/, where the server finds its web viewer (share/mcvr/web)")
    return failures


def check_compose(source_dir):
    compose = source_dir / "docker" / "compose.yaml"
    commands = []
    if shutil.which("docker"):
        version = subprocess.run(["docker", "compose", "version"], capture_output=True)
        if version.returncode == 0:
            commands.append(["docker", "compose"])
    if shutil.which("docker-compose"):
        commands.append(["docker-compose"])
    if not commands:
        print("skipped: neither `docker compose` nor `docker-compose` is installed "
              "(Debian: apt-get install docker-compose)")
        return None
    run = subprocess.run(commands[0] + ["-f", str(compose), "config", "-q"],
                         capture_output=True, text=True)
    if run.returncode != 0:
        return [f"{' '.join(commands[0])} config of {compose} failed: {run.stderr.strip()}"]
    print(f"{' '.join(commands[0])} config: {compose} is valid")
    return []


def main(argv):
    source_dir = Path(argv[2])
    if argv[1] == "runtime":
        failures = check_runtime(source_dir, [Path(a) for a in argv[3:]])
    else:
        failures = check_compose(source_dir)
        if failures is None:
            return SKIPPED
    for f in failures:
        print("FAILED:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
