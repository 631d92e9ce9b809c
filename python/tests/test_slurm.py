"""tools/slurm_observe_train.sh against a real single-node Slurm: slurmctld and slurmd started here
on localhost with a slurm.conf in a temporary folder (auth/none: no munge), free ports, root. The
script submits a 2-task observe array and the dependent merge + train job on a synthetic dataset;
the merged store must equal `frustum3d observe`'s and the model `frustum3d train
--observations`'s. A shard that fails is named and no model is written. Skipped, saying why, when
Slurm cannot start (not root, no Slurm binaries or auth/none plugin, daemons that do not come
up)."""

import glob
import os
import shutil
import socket
import subprocess
import sys
import time

import pytest

from f3d_distributed import assert_same_store
from f3d_testing import CLI, REPO, cli, model_without_timing

SCRIPT = REPO / "tools" / "slurm_observe_train.sh"
SYNTH = ("--dataset", "nuscenes", "--version", "v1.0-synth")
PLUGINS = ["/usr/lib/x86_64-linux-gnu/slurm-wlm", "/usr/lib/slurm-wlm", "/usr/lib64/slurm"]


def why_slurm_cannot_start():
    if os.geteuid() != 0:
        return "not root: slurmd must run as root to start jobs"
    for program in ("slurmctld", "slurmd", "sbatch", "squeue", "sinfo"):
        if shutil.which(program) is None and not os.path.exists(f"/usr/sbin/{program}"):
            return f"no {program} (apt-get install slurm-wlm)"
    if not any(glob.glob(f"{d}/auth_none.so") for d in PLUGINS):
        return "no auth/none plugin of Slurm (slurm-wlm-basic-plugins)"
    return None


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


CONF = """ClusterName=f3dtest
SlurmctldHost=localhost
SlurmctldPort={ctld_port}
SlurmdPort={d_port}
AuthType=auth/none
CredType=cred/none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmUser=root
SlurmdUser=root
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldLogFile={root}/slurmctld.log
SlurmdLogFile={root}/slurmd.log
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
SwitchType=switch/none
SlurmdParameters=config_overrides
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=2000 State=UNKNOWN
PartitionName=f3d Nodes=localhost Default=YES MaxTime=30 State=UP
"""


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    reason = why_slurm_cannot_start()
    if reason:
        pytest.skip(f"Slurm cannot start: {reason}")
    root = tmp_path_factory.mktemp("slurm")
    for sub in ("state", "spool"):
        (root / sub).mkdir()
    conf = root / "slurm.conf"
    conf.write_text(CONF.format(ctld_port=free_port(), d_port=free_port(), root=root))
    env = dict(os.environ, SLURM_CONF=str(conf))
    daemons = []
    try:
        for command in (["slurmctld", "-D", "-f", str(conf)],
                        ["slurmd", "-D", "-N", "localhost", "-f", str(conf)]):
            program = shutil.which(command[0]) or f"/usr/sbin/{command[0]}"
            daemons.append(subprocess.Popen([program, *command[1:]], env=env,
                                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT))
            time.sleep(1)
        deadline = time.time() + 30
        state = ""
        while time.time() < deadline:
            state = subprocess.run(["sinfo", "-h", "-o", "%T"], env=env, capture_output=True,
                                   text=True).stdout.strip()
            if state == "idle":
                break
            if any(d.poll() is not None for d in daemons):
                break
            time.sleep(1)
        if state != "idle":
            logs = "".join((root / name).read_text()[-600:] for name in
                           ("slurmctld.log", "slurmd.log") if (root / name).is_file())
            pytest.skip(f"Slurm cannot start: the node is {state or 'not registered'} after "
                        f"30 s\n{logs}")
        yield env
    finally:
        for d in reversed(daemons):
            d.terminate()
        for d in daemons:
            try:
                d.wait(timeout=15)
            except subprocess.TimeoutExpired:
                d.kill()


@pytest.fixture(scope="module")
def synth_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("slurm_data") / "synth"
    cli("synth", "--out", root, "--scenes", 2, "--samples-per-scene", 3, "--seed", 1,
        "--no-images")
    return root


def run_script(env, work, *observe, train_options=""):
    return subprocess.run(
        ["bash", str(SCRIPT), "--shards", "2", "--work", str(work), "--frustum3d", CLI,
         "--python", sys.executable, "--python-path", env.get("PYTHONPATH", ""),
         "--train-options", train_options, "--wait", "--", *map(str, observe)],
        env=env, capture_output=True, text=True, timeout=240)


def test_the_array_and_the_dependent_train_job(slurm, synth_root, tmp_path):
    work = tmp_path / "work"
    run = run_script(slurm, work, *SYNTH, "--dataroot", synth_root, "--classes", "car",
                     train_options="--learner gbdt")
    logs = "".join(p.read_text() for p in sorted((work / "logs").glob("*.out")))
    assert run.returncode == 0, run.stdout + run.stderr + logs
    assert "observe array" in run.stdout and "merge+train" in run.stdout
    assert (work / "shards" / "shard-0" / "index.json").is_file()
    # The merged store is the unsharded one's, the model the CLI's on it (1 CPU per task).
    cli_store = tmp_path / "cli_store"
    cli("observe", *SYNTH, "--dataroot", synth_root, "--classes", "car", "--threads", 1, "--out",
        cli_store)
    assert_same_store(work / "store", cli_store)
    expected = tmp_path / "model.json"
    cli("train", "--observations", cli_store, "--learner", "gbdt", "--threads", 1, "--out",
        expected)
    assert model_without_timing(work / "model.json") == model_without_timing(expected)


def test_a_failed_shard_is_named_and_no_model_is_trained(slurm, synth_root, tmp_path):
    work = tmp_path / "bad"
    # A version folder the dataset does not have fails in every task.
    run = run_script(slurm, work, "--dataset", "nuscenes", "--version", "v1.0-nosuch",
                     "--dataroot", synth_root)
    assert run.returncode == 1
    assert "shard 0/2 failed" in run.stderr and "shard 1/2 failed" in run.stderr
    assert not (work / "model.json").exists()
    assert "v1.0-nosuch" in (work / "logs" / "observe-0.out").read_text()  # the task's error
