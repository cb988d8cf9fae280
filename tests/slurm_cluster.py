"""A single-node SLURM cluster on localhost for the cluster test: munged, slurmctld and slurmd,
each started in the foreground by this module and stopped by its pid.

Everything lives in one folder (config, munge key and socket, state, logs ``<daemon>.log``) and
the ports are picked free: nothing under /etc or /run is used, so a system SLURM or munge, if
any, is left alone. Needs root (SlurmUser=root) and Debian's slurm-wlm and munge.
"""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

# the daemons and the client commands that the cluster and snakemake-executor-plugin-slurm use
COMMANDS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo", "scontrol", "srun", "scancel")
PARTITION = "dpnc"


def missing_commands() -> list[str]:
    """The commands of :data:`COMMANDS` that are not on PATH (or in /usr/sbin)."""
    search = os.environ.get("PATH", "") + os.pathsep + "/usr/sbin"
    return [command for command in COMMANDS if shutil.which(command, path=search) is None]


def _free_ports(count: int) -> list[int]:
    """``count`` distinct TCP ports that are free now (so that no other SLURM clashes)."""
    probes = [socket.socket(socket.AF_INET, socket.SOCK_STREAM) for _ in range(count)]
    try:
        for probe in probes:
            probe.bind(("127.0.0.1", 0))
        return [probe.getsockname()[1] for probe in probes]
    finally:
        for probe in probes:
            probe.close()


def _memory_mb() -> int:
    """Memory that slurmd will report for this machine, MB (RealMemory may not exceed it)."""
    with open("/proc/meminfo") as meminfo:
        total_kb = next(int(line.split()[1]) for line in meminfo if line.startswith("MemTotal:"))
    return int(0.9 * total_kb / 1024)


def slurm_conf(
    root: Path, partition: str, cpus: int, memory_mb: int, ctld_port: int, slurmd_port: int
) -> str:
    """A minimal slurm.conf for one node, localhost, without an accounting database."""
    return "\n".join(
        [
            "ClusterName=dpnc-test",
            "SlurmctldHost=localhost",
            f"SlurmctldPort={ctld_port}",
            f"SlurmdPort={slurmd_port}",
            "SlurmUser=root",
            "SlurmdUser=root",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            f"AuthInfo=socket={root / 'munge.socket'}",
            f"StateSaveLocation={root / 'state'}",
            f"SlurmdSpoolDir={root / 'spool'}",
            f"SlurmctldPidFile={root / 'slurmctld.pid'}",
            f"SlurmdPidFile={root / 'slurmd.pid'}",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core_Memory",
            "AccountingStorageType=accounting_storage/none",
            "JobAcctGatherType=jobacct_gather/none",
            "JobCompType=jobcomp/none",
            "MpiDefault=none",
            "ReturnToService=2",
            # squeue is the plugin's status command without an accounting database: a finished job
            # must stay visible to it well past the plugin's first status check
            "MinJobAge=300",
            "SlurmctldTimeout=30",
            "SlurmdTimeout=30",
            f"NodeName=localhost CPUs={cpus} RealMemory={memory_mb} State=UNKNOWN",
            f"PartitionName={partition} Nodes=localhost Default=YES MaxTime=INFINITE State=UP",
            "",
        ]
    )


class LocalSlurm:
    """munged + slurmctld + slurmd on localhost, configured and logged under ``root``."""

    def __init__(self, root: Path, partition: str = PARTITION, cpus: int | None = None):
        self.root = Path(root)
        self.partition = partition
        self.cpus = cpus or os.cpu_count() or 1
        self.conf = self.root / "slurm.conf"
        self.processes: dict[str, subprocess.Popen] = {}

    @property
    def environment(self) -> dict[str, str]:
        """os.environ with SLURM_CONF pointing at this cluster (clients and daemons read it) and
        the srun shim first on PATH."""
        path = os.pathsep.join([str(self.root / "bin"), os.environ.get("PATH", ""), "/usr/sbin"])
        return {**os.environ, "SLURM_CONF": str(self.conf), "PATH": path}

    def _write_srun_shim(self) -> None:
        """An ``srun`` that names this cluster's config: the plugin's job step drops SLURM_CONF
        (every SLURM_* but the job's identity) before its nested srun, which on a real cluster
        finds /etc/slurm/slurm.conf instead; this cluster keeps out of /etc."""
        srun = shutil.which("srun")
        shim = self.root / "bin" / "srun"
        shim.parent.mkdir(parents=True, exist_ok=True)
        shim.write_text(f'#!/bin/sh\nSLURM_CONF="{self.conf}" exec {srun} "$@"\n')
        shim.chmod(0o755)

    def start(self, timeout_s: float = 60.0) -> None:
        """Write the config, start the daemons and wait until the node is idle."""
        for folder in ("state", "spool", "munge"):
            (self.root / folder).mkdir(parents=True, exist_ok=True, mode=0o700)
        key = self.root / "munge" / "munge.key"
        key.write_bytes(secrets.token_bytes(1024))
        key.chmod(0o400)
        self.conf.write_text(slurm_conf(self.root, self.partition, self.cpus, _memory_mb(), *_free_ports(2)))
        self._write_srun_shim()
        # --force: munged refuses a socket in a folder that not every user may enter (pytest's
        # temporary folders are 0700); only root's daemons and clients use this one
        self._spawn(
            "munged",
            [
                "munged",
                "--foreground",
                "--force",
                f"--key-file={key}",
                f"--socket={self.root / 'munge.socket'}",
                f"--pid-file={self.root / 'munge' / 'munged.pid'}",
                f"--seed-file={self.root / 'munge' / 'munged.seed'}",
            ],
        )
        self._wait_for(lambda: (self.root / "munge.socket").exists(), timeout_s, "munged's socket")
        self._spawn("slurmctld", ["slurmctld", "-D", "-f", str(self.conf)])
        self._spawn("slurmd", ["slurmd", "-D", "-N", "localhost", "-f", str(self.conf)])
        self._wait_for(self.node_is_idle, timeout_s, "the node to be idle in sinfo")

    def node_is_idle(self) -> bool:
        result = self._client("sinfo", "--noheader", f"--partition={self.partition}", "--format=%t")
        return result.returncode == 0 and result.stdout.split() == ["idle"]

    def _client(self, *command: str) -> subprocess.CompletedProcess:
        return subprocess.run(command, capture_output=True, text=True, env=self.environment, timeout=30)

    def _cancel_jobs(self, timeout_s: float) -> None:
        self._client("scancel", f"--partition={self.partition}")
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            active = self._client("squeue", "--noheader", "--states=PENDING,RUNNING,COMPLETING")
            if active.returncode != 0 or not active.stdout.strip():
                return
            time.sleep(1)

    def _spawn(self, name: str, command: list[str]) -> None:
        log = open(self.root / f"{name}.log", "w")  # in the foreground, each logs to stderr
        self.processes[name] = subprocess.Popen(
            command, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=self.environment
        )
        log.close()

    def _wait_for(self, condition, timeout_s: float, what: str) -> None:
        deadline = time.monotonic() + timeout_s
        while not condition():
            exited = {
                name: process.returncode
                for name, process in self.processes.items()
                if process.poll() is not None
            }
            if exited or time.monotonic() > deadline:
                reason = f"exited: {exited}" if exited else f"not within {timeout_s:.0f} s"
                raise RuntimeError(f"waiting for {what}: {reason}\n{self.logs()}")
            time.sleep(0.5)

    def logs(self, lines: int = 20) -> str:
        """The last lines of every daemon's log, for an error message."""
        tails = [
            f"--- {path.name}\n" + "\n".join(path.read_text(errors="replace").splitlines()[-lines:])
            for path in sorted(self.root.glob("*.log"))
        ]
        return "\n".join(tails)

    def stop(self, timeout_s: float = 60.0) -> None:
        """Cancel the jobs left (a run that failed or timed out), then stop every daemon this
        object started (slurmd first), by pid, and wait for each."""
        if self.processes.get("slurmctld") and self.processes["slurmctld"].poll() is None:
            self._cancel_jobs(timeout_s)
        for name in ("slurmd", "slurmctld", "munged"):
            process = self.processes.pop(name, None)
            if process is None or process.poll() is not None:
                continue
            process.send_signal(signal.SIGTERM)
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
