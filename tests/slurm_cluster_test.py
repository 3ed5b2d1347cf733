#!/usr/bin/env python3
"""`mjbench sweep --slurm` on a real single-node Slurm cluster started here (ctest: slurm_cluster).

Starts munged, slurmctld and slurmd (Debian's munge and slurm-wlm) with a slurm.conf of one node
of 2 CPUs and every state folder, socket and log under one temporary folder; runs an oracle sweep
of 2 tasks x 4 episodes here and the same sweep as a job array of 4 shards, and checks that the
records (timings aside) and the tables are the same, that `mjbench status` says so, and that
submitting it again submits nothing. Then it submits the sweep into a second folder, cancels one
array task while its sweep runs (scancel), resubmits, and checks that exactly the missing shard
ran and that no episode is lost or recorded twice. The daemons are stopped at the end, also when a
check fails.

The daemons run as root (slurmd starts jobs as their users): without root the test is skipped
(exit 77, which ctest shows as skipped) saying so. A missing Slurm or munge, or daemons that do not
come up, fail it with the reason and the daemons' logs.

Usage: slurm_cluster_test.py MJBENCH_BINARY
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SKIP = 77
# One node of 2 CPUs: the 4 array tasks (1 CPU each) run two at a time.
SHARDS = 4
PROTOCOL = {
    "name": "slurm_check",
    "description": "two cheap tasks for the Slurm test",
    "tasks": ["reach_target", "turn_tap"],
    "cameras": ["front"],
    "observation": ["rgb"],
    "image_size": 64,
    "train_demos": 1,
    "eval_episodes": 4,
    "seeds": 1,
    "episode_length": 25,
    "variations": "all",
}


class Failure(Exception):
    pass


def log(message):
    print("slurm_cluster_test: " + message, flush=True)


def tail(path, lines=25):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError as e:
        return "(%s)" % e


def free_ports(n):
    sockets = [socket.socket() for _ in range(n)]
    for s in sockets:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in sockets]
    for s in sockets:
        s.close()
    return ports


class Cluster:
    """munged, slurmctld and slurmd in the foreground (-F/-D), children of this process."""

    def __init__(self, root):
        self.root = root
        self.processes = []
        self.logs = {}
        self.env = dict(os.environ)
        self.env["SLURM_CONF"] = os.path.join(root, "slurm.conf")

    def start(self):
        munge_dir = os.path.join(self.root, "munge")
        os.makedirs(munge_dir)
        key = os.path.join(munge_dir, "munge.key")
        self.socket = os.path.join(munge_dir, "munge.socket")
        run(["mungekey", "--create", "--keyfile=" + key], "mungekey")
        os.chmod(key, 0o400)
        self.spawn("munged", ["munged", "--foreground", "--key-file=" + key, "--socket=" + self.socket,
                              "--pid-file=" + os.path.join(munge_dir, "munged.pid"),
                              "--log-file=" + os.path.join(munge_dir, "munged.log"),
                              "--seed-file=" + os.path.join(munge_dir, "munged.seed")])
        self.wait_for(lambda: os.path.exists(self.socket), 10, "munged did not create its socket")

        host = socket.gethostname().split(".")[0]
        controller_port, node_port = free_ports(2)
        for d in ("state", "spool"):
            os.makedirs(os.path.join(self.root, d))
        conf = f"""ClusterName=mjbenchtest
SlurmctldHost={host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={self.socket}
CredType=cred/munge
SlurmctldPort={controller_port}
SlurmdPort={node_port}
StateSaveLocation={self.root}/state
SlurmdSpoolDir={self.root}/spool
SlurmctldPidFile={self.root}/slurmctld.pid
SlurmdPidFile={self.root}/slurmd.pid
SlurmctldLogFile={self.root}/slurmctld.log
SlurmdLogFile={self.root}/slurmd.log
MailProg=/bin/true
# No cgroups: a container (CI) may have none to give; processes are tracked by parentage.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
KillWait=5
# The node is declared with 2 CPUs whatever the machine has.
SlurmdParameters=config_overrides
NodeName={host} NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP
"""
        with open(self.env["SLURM_CONF"], "w") as f:
            f.write(conf)
        self.spawn("slurmctld", ["slurmctld", "-D", "-c", "-f", self.env["SLURM_CONF"]])
        self.spawn("slurmd", ["slurmd", "-D", "-N", host, "-f", self.env["SLURM_CONF"]])

        def node_idle():
            r = subprocess.run(["sinfo", "-h", "-o", "%T"], env=self.env, capture_output=True, text=True)
            return r.returncode == 0 and r.stdout.strip() == "idle"

        self.wait_for(node_idle, 30, "the node did not come up idle in sinfo within 30 s")

    def spawn(self, name, argv):
        out = os.path.join(self.root, name + ".out")
        self.logs[name] = out
        with open(out, "w") as f:
            p = subprocess.Popen(argv, env=self.env, stdout=f, stderr=subprocess.STDOUT)
        self.processes.append((name, p))

    def wait_for(self, ready, seconds, what):
        deadline = time.time() + seconds
        while time.time() < deadline:
            for name, p in self.processes:
                if p.poll() is not None:
                    raise Failure(f"Slurm cannot start here: {name} exited with status {p.returncode}\n"
                                  + self.diagnostics())
            if ready():
                return
            time.sleep(0.2)
        raise Failure("Slurm cannot start here: " + what + "\n" + self.diagnostics())

    def diagnostics(self):
        parts = []
        for name, path in sorted(self.logs.items()):
            parts.append(f"--- {name} ({path}):\n{tail(path)}")
        for name in ("slurmctld.log", "slurmd.log", "munge/munged.log"):
            parts.append(f"--- {name}:\n{tail(os.path.join(self.root, name))}")
        return "\n".join(parts)

    def stop(self):
        subprocess.run(["scancel", "--user=root"], env=self.env, capture_output=True)
        for name, p in reversed(self.processes):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


def run(argv, what, env=None):
    r = subprocess.run(argv, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        raise Failure(f"{what} failed (exit {r.returncode}): {' '.join(argv)}\n{r.stdout}{r.stderr}")
    return r.stdout


def records(folder):
    """(task, episode, seed index) -> record without its timings, from every records file; and the
    number of lines (an episode recorded twice is one key but two lines)."""
    by_episode, lines = {}, 0
    for name in sorted(os.listdir(folder)):
        if name.startswith("records-") and name.endswith(".jsonl"):
            with open(os.path.join(folder, name)) as f:
                for line in f:
                    r = json.loads(line)
                    r.pop("timings")
                    lines += 1
                    by_episode[(r["task"], r["episode"], r["seed_index"])] = r
    return by_episode, lines


def lines_of(path):
    if not os.path.exists(path):
        return 0
    with open(path) as f:
        return sum(1 for _ in f)


def check(condition, message):
    if not condition:
        raise Failure(message)


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    mjbench = os.path.abspath(sys.argv[1])
    if os.geteuid() != 0:
        print("SKIPPED: slurm_cluster_test needs root (slurmd runs jobs as their users, and CI runs as root); "
              "this user is uid %d" % os.geteuid(), flush=True)
        return SKIP
    missing = [p for p in ("munged", "mungekey", "munge", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo")
               if shutil.which(p) is None]
    if missing:
        print("FAILED: Slurm cannot start here: %s not found (Debian packages slurm-wlm and munge; "
              "scripts/setup.sh installs them)" % ", ".join(missing), flush=True)
        return 1

    started = time.time()
    # munged wants every folder above its socket searchable by all and writable by no one else.
    root = tempfile.mkdtemp(prefix="mjbench-slurm-", dir="/tmp")
    os.chmod(root, 0o755)
    cluster = Cluster(root)
    ok = False
    try:
        cluster.start()
        log("munged, slurmctld and slurmd up in %.1f s (%s)" % (time.time() - started, root))
        env = cluster.env
        protocol = os.path.join(root, "protocol.json")
        with open(protocol, "w") as f:
            json.dump(PROTOCOL, f)
        sweep = [mjbench, "sweep", "--protocol", protocol, "--policy", "oracle"]

        def submit(out):
            text = run(sweep + ["--out", out, "--slurm", "--shards", str(SHARDS)], "mjbench sweep --slurm", env)
            words = text.split()
            check(text.startswith("submitted job "), "no job submitted:\n" + text)
            return words[2].rstrip(":"), text

        def wait(job, seconds=120):
            deadline = time.time() + seconds
            while time.time() < deadline:
                r = subprocess.run(["squeue", "-h", "-j", job], env=env, capture_output=True, text=True)
                if r.returncode != 0 or not r.stdout.strip():
                    return
                time.sleep(0.2)
            raise Failure(f"job {job} did not finish within {seconds} s\n" + cluster.diagnostics())

        def status(out):
            return run([mjbench, "status", out], "mjbench status", env)

        # The reference: the same sweep here, on 2 workers.
        local = os.path.join(root, "local")
        run(sweep + ["--out", local, "--workers", "2"], "local sweep")
        expected, _ = records(local)
        check(len(expected) == 8, "the local sweep recorded %d episodes, expected 8" % len(expected))

        # 1. The sweep as 4 array tasks.
        first = os.path.join(root, "slurm")
        t0 = time.time()
        job, text = submit(first)
        check("4 array tasks (shards 0-3 of 4), 8 episodes to run" in text, "unexpected submission:\n" + text)
        wait(job)
        latency = time.time() - t0
        log("sbatch to finished, 8 episodes in 4 array tasks on 2 CPUs: %.1f s" % latency)
        for shard in range(SHARDS):
            n = lines_of(os.path.join(first, "records-%dof%d.jsonl" % (shard, SHARDS)))
            check(n == 2, "shard %d recorded %d episodes, expected 2; its log:\n%s" % (
                shard, n, tail(os.path.join(first, "slurm", "sweep-%s_%d.out" % (job, shard)))))
        got, lines = records(first)
        check(lines == 8 and got == expected, "the job array's records differ from the local sweep's")
        tables = [run([mjbench, "tables", d], "mjbench tables") for d in (local, first)]
        check(tables[0] == tables[1], "tables differ:\n%s\n%s" % tuple(tables))
        s = status(first)
        check("all     8/8 episodes, 8 successes; 4 of 4 shards finished" in s, "status:\n" + s)
        again = run(sweep + ["--out", first, "--slurm", "--shards", str(SHARDS)], "resubmission", env)
        check("nothing submitted" in again, "a complete sweep was submitted again:\n" + again)

        # 2. One array task cancelled mid-run, then the sweep submitted again.
        second = os.path.join(root, "cancelled")
        job, _ = submit(second)
        lock = os.path.join(second, "records-1of%d.jsonl.lock" % SHARDS)
        deadline, pid = time.time() + 60, 0
        while time.time() < deadline and not pid:
            try:
                with open(lock) as f:
                    pid = int(f.read().strip() or 0)
            except (OSError, ValueError):
                pid = 0
            if not pid:
                time.sleep(0.05)
        check(pid > 0, "shard 1's sweep did not start within 60 s\n" + cluster.diagnostics())
        # Its two episodes take about a second: stopped, it stays mid-run whatever this machine's
        # speed until the cancel ends it (Slurm signals SIGCONT and SIGTERM, SIGKILL after KillWait).
        os.kill(pid, signal.SIGSTOP)
        recorded_before = lines_of(os.path.join(second, "records-1of%d.jsonl" % SHARDS))
        check(recorded_before < 2, "shard 1 had finished before it could be cancelled")
        s = status(second)
        check("running (pid %d)" % pid in s, "status does not show shard 1 running:\n" + s)
        run(["scancel", "%s_1" % job], "scancel", env)
        wait(job)
        # Continued to end, it may have recorded the episode its worker had finished meanwhile.
        recorded = lines_of(os.path.join(second, "records-1of%d.jsonl" % SHARDS))
        check(recorded < 2, "the cancelled shard finished")
        s = status(second)
        check("3 of 4 shards finished" in s and "incomplete" in s, "status after the cancel:\n" + s)
        log("shard 1 cancelled with %d of its 2 episodes recorded" % recorded)
        job, text = submit(second)
        check("1 array task (shards 1 of 4), %d episodes to run" % (2 - recorded) in text,
              "the resubmission is not the cancelled shard's missing episodes:\n" + text)
        wait(job)
        got, lines = records(second)
        check(lines == 8, "after the resubmission the folder holds %d records, expected 8 (none twice)" % lines)
        check(got == expected, "after the resubmission the records differ from the local sweep's")
        tables = run([mjbench, "tables", second], "mjbench tables")
        check(tables == run([mjbench, "tables", local], "mjbench tables"), "tables differ after the resubmission")
        s = status(second)
        check("4 of 4 shards finished" in s, "status after the resubmission:\n" + s)
        log("passed in %.1f s" % (time.time() - started))
        ok = True
        return 0
    except Failure as e:
        print("FAILED: %s" % e, flush=True)
        return 1
    except OSError as e:
        print("FAILED: %s" % e, flush=True)
        return 1
    finally:
        cluster.stop()
        if ok:
            shutil.rmtree(root, ignore_errors=True)
        else:
            print("slurm_cluster_test: logs and folders kept in " + root, flush=True)


if __name__ == "__main__":
    sys.exit(main())
