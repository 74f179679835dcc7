"""The node tests' harness: each graph's ROS_DOMAIN_ID is its own on the whole machine."""

import os
import signal
import subprocess
import sys

from ros_harness import claim_domain_id, domain_lock_path, NodeProcess, own_domain_ids, \
    try_lock_domain_id


def test_a_claimed_domain_id_is_refused_to_every_other_process_until_released():
    domain_id, lock = claim_domain_id()
    assert domain_id in own_domain_ids()
    other_process = [sys.executable, '-c',
                     'import fcntl, sys; f = open(sys.argv[1], "w")\n'
                     'try:\n    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)\n'
                     'except BlockingIOError:\n    sys.exit(3)',
                     str(domain_lock_path(domain_id))]
    try:
        assert try_lock_domain_id(domain_id) is None
        assert subprocess.run(other_process, timeout=30).returncode == 3
    finally:
        lock.close()
    assert subprocess.run(other_process, timeout=30).returncode == 0
    again = try_lock_domain_id(domain_id)
    assert again is not None
    again.close()


def test_a_graph_takes_the_id_that_no_other_holds():
    own = own_domain_ids()
    free = own[len(own) // 2]
    held = [try_lock_domain_id(domain_id) for domain_id in own if domain_id != free]
    try:
        domain_id, lock = claim_domain_id()
        lock.close()
        assert domain_id == free
    finally:
        for lock in held:
            if lock is not None:
                lock.close()


def test_a_process_that_does_not_exit_0_leaves_the_end_of_its_output_on_stderr(capsys):
    # An ``assert node.stop() == 0`` that fails says only the code: the output says why.
    failing = NodeProcess([sys.executable, '-c', 'print("the reason", flush=True)\n'
                           'raise SystemExit(3)', 'some_node'], dict(os.environ))
    failing.process.wait(30)
    assert failing.stop(signal.SIGINT) == 3
    assert capsys.readouterr().err == ('some_node exited 3 (before the signal); its output '
                                       'ends:\nthe reason\n\n')
    quiet = NodeProcess([sys.executable, '-c', 'import time; time.sleep(30)', 'some_node'],
                        dict(os.environ))
    assert quiet.stop(signal.SIGTERM) == -signal.SIGTERM
    assert capsys.readouterr().err.startswith('some_node exited -15 (after the signal)')
    fine = NodeProcess([sys.executable, '-c', 'print("done")', 'some_node'], dict(os.environ))
    fine.process.wait(30)
    assert fine.stop(signal.SIGINT) == 0 and capsys.readouterr().err == ''
