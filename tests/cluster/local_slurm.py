"""A real one-node SLURM on this machine, for the cluster tests (tests/cluster/).

munge, MariaDB, slurmdbd, slurmctld and slurmd from Debian's packages (`apt-get install munge
mariadb-server slurmdbd slurmctld slurmd slurm-client`), started as root with a generated
slurm.conf for this host (the CPUs and memory `slurmd -C` reports), accounting through slurmdbd
(the SLURM executor plugin queries job states with `sacct`), one partition and one account;
everything (configuration, munge key and socket, database, spool, state, logs) lives under one
temporary folder, the ports are picked free, and nothing touches the machine's own /etc/slurm or
services. Leaving the `with` block (also on an exception) cancels every job, stops every daemon
it started, by process id, and removes the folder.

    with LocalSlurm() as slurm:
        subprocess.run(["sbatch", "--wrap", "hostname"], env=slurm.env)

`python tests/cluster/local_slurm.py` starts it, runs one job through sbatch and sacct, stops it
and prints one line: that it works, or why it cannot start.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEBIAN_PACKAGES = ["munge", "mariadb-server", "slurmdbd", "slurmctld", "slurmd", "slurm-client"]
PROGRAMS = ["unshare", "munged", "mariadb-install-db", "mariadbd", "slurmdbd", "slurmctld", "slurmd",
            "sbatch", "sacct", "sacctmgr", "scontrol", "squeue", "scancel", "sinfo"]
SBIN = ["/usr/sbin", "/usr/bin", "/sbin", "/bin"]


class SchedulerError(RuntimeError):
    """The local scheduler cannot start here; the message is one line saying why."""


def _which(name: str) -> str | None:
    path = os.pathsep.join([os.environ.get("PATH", ""), *SBIN])
    return shutil.which(name, path=path)


def _free_ports(count: int) -> list[int]:
    sockets, ports = [], []
    for _ in range(count):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        sockets.append(s)
        ports.append(s.getsockname()[1])
    for s in sockets:
        s.close()
    return ports


def _wait(predicate, timeout: float, what: str, log: Path | None = None, interval: float = 0.3):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(interval)
    tail = ""
    if log is not None and log.exists():
        lines = [line for line in log.read_text(errors="replace").splitlines() if line.strip()]
        tail = f" (last log line: {lines[-1].strip()})" if lines else ""
    raise SchedulerError(f"{what} did not come up within {timeout:.0f} s{tail}")


def _port_open(port: int) -> bool:
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=1):
            return True
    except OSError:
        return False


def host_config() -> tuple[str, str]:
    """(node name, the node line of `slurmd -C` without its name and uptime) for this host."""
    out = subprocess.run([_which("slurmd") or "slurmd", "-C"], capture_output=True, text=True, check=True).stdout
    line = next(line for line in out.splitlines() if line.startswith("NodeName="))
    fields = dict(item.split("=", 1) for item in line.split())
    name = fields.pop("NodeName")
    return name, " ".join(f"{k}={v}" for k, v in fields.items())


class LocalSlurm:
    """One SLURM cluster (controller, one node, accounting) under a temporary folder."""

    def __init__(self, cluster: str = "campaign", partition: str = "campaign", account: str = "campaign",
                 min_job_age: int = 600):
        self.cluster, self.partition, self.account = cluster, partition, account
        self.min_job_age = min_job_age
        self.root: Path | None = None
        self.node = ""
        self.cpus = 0
        self.memory_mb = 0
        self.env: dict[str, str] = {}
        self._procs: list[tuple[str, subprocess.Popen]] = []

    # -- lifecycle ------------------------------------------------------------------------------
    def __enter__(self) -> "LocalSlurm":
        try:
            self.start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def start(self) -> None:
        if os.geteuid() != 0:
            raise SchedulerError("the local SLURM needs root (its daemons run as SlurmUser=root)")
        missing = [name for name in PROGRAMS if _which(name) is None]
        if missing:
            raise SchedulerError(f"missing {', '.join(missing)}: apt-get install {' '.join(DEBIAN_PACKAGES)}")
        self.root = Path(tempfile.mkdtemp(prefix="slurm-"))  # short: it holds the sockets
        os.chmod(self.root, 0o755)
        for sub in ("etc", "munge", "db", "state", "spool", "log", "run"):
            (self.root / sub).mkdir(mode=0o700)
        ctld_port, slurmd_port, dbd_port, db_port = _free_ports(4)
        self.node, node_line = host_config()
        fields = dict(item.split("=", 1) for item in node_line.split())
        self.cpus, self.memory_mb = int(fields["CPUs"]), int(fields["RealMemory"])
        conf = self.root / "etc" / "slurm.conf"
        munge_socket = self.root / "munge" / "munge.socket"
        self.env = dict(os.environ, SLURM_CONF=str(conf))
        self.env["PATH"] = os.pathsep.join([self.env.get("PATH", ""), *SBIN])
        self._start_munge(munge_socket)
        self._start_mariadb(db_port)
        self._write_configs(conf, munge_socket, ctld_port, slurmd_port, dbd_port, db_port, node_line)
        self._start("slurmdbd", [_which("slurmdbd"), "-D"], self.root / "log" / "slurmdbd.log")
        _wait(lambda: _port_open(dbd_port), 60, "slurmdbd", self.root / "log" / "slurmdbd.log")
        self._add_associations()
        self._start("slurmctld", [_which("slurmctld"), "-D", "-c"], self.root / "log" / "slurmctld.log")
        _wait(lambda: _port_open(ctld_port), 60, "slurmctld", self.root / "log" / "slurmctld.log")
        # The node sees its configuration at the default path, as a real compute node does, but in
        # a private mount namespace of slurmd and its jobs only: the SLURM executor's job step
        # plugin drops SLURM_CONF from the environment of the `srun` it runs inside each job.
        Path("/etc/slurm").mkdir(exist_ok=True)
        self._start("slurmd", [_which("unshare"), "--mount", "--propagation", "private", "--", "sh", "-c",
                               'mount --bind "$0" /etc/slurm && exec "$@"', str(self.root / "etc"),
                               _which("slurmd"), "-D", "-N", self.node], self.root / "log" / "slurmd.log")
        _wait(lambda: self.node_state() in {"idle", "mixed", "allocated"}, 60,
              f"node {self.node} (state {self.node_state() or 'unknown'})", self.root / "log" / "slurmd.log")

    def stop(self) -> None:
        if self.root is None:
            return
        if any(name == "slurmctld" and proc.poll() is None for name, proc in self._procs):
            subprocess.run(["scancel", "--full", "-u", "root"], env=self.env, capture_output=True, timeout=30)
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and self.queue():
                time.sleep(1)
        for name, proc in reversed(self._procs):
            self._terminate(proc)
        self._procs.clear()
        self._kill_leftovers()
        shutil.rmtree(self.root, ignore_errors=True)
        self.root = None

    # -- queries --------------------------------------------------------------------------------
    def run(self, *args: str, check: bool = True, timeout: float = 60) -> subprocess.CompletedProcess:
        result = subprocess.run(list(args), env=self.env, capture_output=True, text=True, timeout=timeout)
        if check and result.returncode != 0:
            raise SchedulerError(f"{' '.join(args)}: {(result.stderr or result.stdout).strip()}")
        return result

    def node_state(self) -> str:
        result = subprocess.run(["sinfo", "-h", "-N", "-o", "%T", "-n", self.node], env=self.env,
                                capture_output=True, text=True, timeout=30)
        return result.stdout.strip().rstrip("*~#!%$@^-").lower() if result.returncode == 0 else ""

    def queue(self) -> list[tuple[str, str, str, str]]:
        """(job id, name, state, comment) of every job slurmctld holds that has not ended (sacct
        shows a job's comment only once it has ended)."""
        result = subprocess.run(["squeue", "-h", "-o", "%i|%j|%T|%k"], env=self.env, capture_output=True,
                                text=True, timeout=30)
        if result.returncode != 0:
            return []
        return [tuple(line.split("|", 3)) for line in result.stdout.splitlines() if line.strip()]

    def accounting(self, fields: str = "JobIDRaw,JobName,State,Partition,Account,AllocCPUS,ReqMem,Timelimit,Comment,ExitCode,Start,End,Elapsed") -> list[dict[str, str]]:
        """The scheduler's job records (sacct, allocations only, every job of this cluster)."""
        names = fields.split(",")
        out = self.run("sacct", "-X", "-a", "-n", "-P", "-D", "--starttime", "now-1days", "-o", fields).stdout
        rows = [dict(zip(names, line.split("|", len(names) - 1))) for line in out.splitlines() if line.strip()]
        return rows

    def log(self, name: str) -> str:
        path = (self.root or Path("/nonexistent")) / "log" / f"{name}.log"
        return path.read_text(errors="replace") if path.exists() else ""

    # -- daemons --------------------------------------------------------------------------------
    def _start(self, name: str, argv: list[str], log: Path) -> subprocess.Popen:
        out = open(self.root / "log" / f"{name}.out", "ab")
        proc = subprocess.Popen(argv, env=self.env, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        out.close()
        self._procs.append((name, proc))
        time.sleep(0.2)
        if proc.poll() is not None:
            text = (self.root / "log" / f"{name}.out").read_text(errors="replace").strip().splitlines()
            if log.exists():
                text += log.read_text(errors="replace").strip().splitlines()
            raise SchedulerError(f"{name} exited at start (status {proc.returncode}): "
                                 f"{text[-1] if text else 'no output'}")
        return proc

    @staticmethod
    def _terminate(proc: subprocess.Popen, grace: float = 20) -> None:
        if proc.poll() is not None:
            return
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(grace)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(10)

    def _kill_leftovers(self) -> None:
        """Processes still carrying this cluster's SLURM_CONF (job steps, job scripts): by pid."""
        marker = f"SLURM_CONF={self.env.get('SLURM_CONF')}".encode()
        for _ in range(2):
            found = []
            for entry in Path("/proc").iterdir():
                if not entry.name.isdigit() or int(entry.name) == os.getpid():
                    continue
                try:
                    environ = (entry / "environ").read_bytes().split(b"\0")
                except OSError:
                    continue
                if marker in environ:
                    found.append(int(entry.name))
            for pid in found:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            if not found:
                return
            time.sleep(1)

    def _start_munge(self, sock: Path) -> None:
        key = self.root / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o600)
        log = self.root / "log" / "munged.log"
        self._start("munged", [_which("munged"), "-F", "--force", f"--socket={sock}", f"--key-file={key}",
                               f"--pid-file={self.root / 'run' / 'munged.pid'}", f"--log-file={log}",
                               f"--seed-file={self.root / 'munge' / 'munge.seed'}"], log)
        _wait(sock.exists, 30, "munged", log)

    def _start_mariadb(self, port: int) -> None:
        datadir = self.root / "db"
        log = self.root / "log" / "mariadb.log"
        result = subprocess.run([_which("mariadb-install-db"), "--no-defaults", f"--datadir={datadir}", "--user=root",
                                 "--auth-root-authentication-method=normal", "--skip-test-db"],
                                capture_output=True, text=True, timeout=300)
        if result.returncode != 0:
            raise SchedulerError(f"mariadb-install-db failed: {(result.stderr or result.stdout).strip().splitlines()[-1:]}")
        self._start("mariadbd", [_which("mariadbd"), "--no-defaults", f"--datadir={datadir}", "--user=root",
                                 f"--port={port}", "--bind-address=127.0.0.1", "--skip-grant-tables",
                                 f"--socket={self.root / 'run' / 'mysql.sock'}",
                                 f"--pid-file={self.root / 'run' / 'mariadb.pid'}", f"--log-error={log}",
                                 "--innodb-buffer-pool-size=64M"], log)

        def ready() -> bool:  # the server greets a client once it accepts connections
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=2) as s:
                    return len(s.recv(16)) > 0
            except OSError:
                return False
        _wait(ready, 120, "mariadbd", log)

    def _write_configs(self, conf, munge_socket, ctld_port, slurmd_port, dbd_port, db_port, node_line) -> None:
        r = self.root
        (r / "etc" / "plugstack.conf").write_text("")
        conf.write_text("\n".join([
            f"ClusterName={self.cluster}",
            f"SlurmctldHost={self.node}(127.0.0.1)",
            "SlurmUser=root",
            "SlurmdUser=root",
            f"SlurmctldPort={ctld_port}",
            f"SlurmdPort={slurmd_port}",
            "AuthType=auth/munge",
            f"AuthInfo=socket={munge_socket}",
            "CredType=cred/munge",
            f"StateSaveLocation={r / 'state'}",
            f"SlurmdSpoolDir={r / 'spool'}",
            f"SlurmctldPidFile={r / 'run' / 'slurmctld.pid'}",
            f"SlurmdPidFile={r / 'run' / 'slurmd.pid'}",
            f"SlurmctldLogFile={r / 'log' / 'slurmctld.log'}",
            f"SlurmdLogFile={r / 'log' / 'slurmd.log'}",
            f"PlugStackConfig={r / 'etc' / 'plugstack.conf'}",
            "SlurmctldDebug=info",
            "SlurmdDebug=info",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "JobAcctGatherType=jobacct_gather/linux",
            "JobAcctGatherFrequency=10",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core_Memory",
            "SchedulerType=sched/backfill",
            "AccountingStorageType=accounting_storage/slurmdbd",
            "AccountingStorageHost=localhost",
            f"AccountingStoragePort={dbd_port}",
            f"AccountingStoragePass={munge_socket}",   # the munge socket towards slurmdbd
            "AccountingStorageEnforce=associations,limits",
            "AccountingStoreFlags=job_comment",
            "JobCompType=jobcomp/none",
            "MpiDefault=none",
            "ReturnToService=2",
            f"MinJobAge={self.min_job_age}",
            "KillWait=10",
            "InactiveLimit=0",
            "MailProg=/bin/true",
            f"NodeName={self.node} NodeAddr=127.0.0.1 {node_line} State=UNKNOWN",
            f"PartitionName={self.partition} Nodes={self.node} Default=YES MaxTime=INFINITE State=UP",
            "",
        ]))
        dbd = r / "etc" / "slurmdbd.conf"
        dbd.write_text("\n".join([
            "AuthType=auth/munge",
            f"AuthInfo=socket={munge_socket}",
            "DbdHost=localhost",
            f"DbdPort={dbd_port}",
            "SlurmUser=root",
            f"PidFile={r / 'run' / 'slurmdbd.pid'}",
            f"LogFile={r / 'log' / 'slurmdbd.log'}",
            "DebugLevel=info",
            "StorageType=accounting_storage/mysql",
            "StorageHost=127.0.0.1",
            f"StoragePort={db_port}",
            "StorageUser=root",
            "StorageLoc=slurm_acct_db",
            "",
        ]))
        dbd.chmod(0o600)

    def _add_associations(self) -> None:
        steps = [["sacctmgr", "-i", "add", "cluster", self.cluster],
                 ["sacctmgr", "-i", "add", "account", self.account, f"cluster={self.cluster}"],
                 ["sacctmgr", "-i", "add", "user", "root", f"account={self.account}", f"cluster={self.cluster}",
                  f"defaultaccount={self.account}"]]
        for argv in steps:
            deadline = time.monotonic() + 30
            while True:
                result = self.run(*argv, check=False)
                text = (result.stdout + result.stderr).lower()
                if result.returncode == 0 or "already exists" in text or "nothing new added" in text:
                    break
                if time.monotonic() > deadline:
                    raise SchedulerError(f"{' '.join(argv)}: {(result.stderr or result.stdout).strip()}")
                time.sleep(1)


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description="Start a one-node SLURM under a temporary folder, run one job "
                                     "through sbatch and sacct, stop everything; print whether it works.")
    parser.parse_args(argv)
    try:
        with LocalSlurm() as slurm:
            job = slurm.run("sbatch", "--parsable", "-J", "probe", "-c", "1", "--mem", "100", "-t", "1",
                            "-o", os.devnull, "--wait", "--wrap", "true", timeout=120).stdout.strip().split(";")[0]
            deadline = time.monotonic() + 60
            while True:
                rows = [row for row in slurm.accounting() if row["JobIDRaw"] == job]
                if rows and rows[0]["State"] == "COMPLETED":
                    break
                if time.monotonic() > deadline:
                    raise SchedulerError(f"job {job} not recorded as COMPLETED by sacct: {rows}")
                time.sleep(1)
            print(f"local SLURM works: node {slurm.node} ({slurm.cpus} CPUs, {slurm.memory_mb} MB), "
                  f"job {job} ran through sbatch and sacct")
        return 0
    except SchedulerError as exc:
        print(f"local SLURM cannot start: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
