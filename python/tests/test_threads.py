"""Simulation.run and Python's threads: the GIL is released while the engine steps, and Ctrl-C
(SIGINT) stops a long run at a whole step with KeyboardInterrupt, the simulation still usable."""

import os
import signal
import threading
import time

import particles


def test_keyboard_interrupt_leaves_a_usable_simulation(pile_file):
    scene = particles.Scene.from_toml(pile_file)
    sim = particles.Simulation(scene)
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    started = time.monotonic()
    try:
        sim.run(10**9)
        raise AssertionError("the run was not interrupted")
    except KeyboardInterrupt:
        pass
    finally:
        timer.cancel()
    assert time.monotonic() - started < 5.0
    stopped = sim.step
    assert 0 < stopped < 10**9
    # Usable: it goes on, and to the state an uninterrupted run reaches.
    sim.run(50)
    straight = particles.Simulation(scene)
    straight.run(stopped + 50)
    assert sim.state_hash() == straight.state_hash()


def test_the_gil_is_released_during_run(pile_file):
    sim = particles.Simulation(particles.Scene.from_toml(pile_file, overrides={"particles.count": 300}))
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    worker = threading.Thread(target=count)
    worker.start()
    time.sleep(0.05)
    begin = time.monotonic()
    sim.run(100000)
    end = time.monotonic()
    stop.set()
    worker.join()
    during = [t for t in ticks if begin < t < end]
    # A thread that held the GIL for the whole run would leave none; with it released, the
    # counter ticks about once a millisecond throughout.
    assert end - begin > 0.2, "the run is too short to tell"
    assert len(during) > 0.25 * (end - begin) / 0.001


def test_another_thread_cannot_touch_a_running_simulation(pile_file):
    sim = particles.Simulation(particles.Scene.from_toml(pile_file))
    seen = []

    def meddle():
        for call in (sim.positions, lambda: sim.step, lambda: sim.run(1)):
            try:
                call()
                seen.append(None)
            except RuntimeError as e:
                seen.append(str(e))
        os.kill(os.getpid(), signal.SIGINT)  # then stop the run

    timer = threading.Timer(0.3, meddle)
    timer.start()
    try:
        sim.run(10**9)
    except KeyboardInterrupt:
        pass
    timer.join()
    assert seen == ["the simulation is running (Simulation.run in another thread)"] * 3
    sim.run(10)  # and usable afterwards


def test_two_simulations_in_two_threads_give_their_own_results(pile_file):
    scenes = [particles.Scene.from_toml(pile_file, overrides={"contacts.damping": d}) for d in (2.0, 20.0)]
    expected = []
    for scene in scenes:
        alone = particles.Simulation(scene, backend="tbb" if "tbb" in particles.available_backends() else None,
                                     threads=2, grain=0)
        alone.run(300)
        expected.append(alone.state_hash())
    sims = [particles.Simulation(scene, threads=2, grain=0) for scene in scenes]
    workers = [threading.Thread(target=sim.run, args=(300,)) for sim in sims]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    assert [sim.state_hash() for sim in sims] == expected
    assert expected[0] != expected[1]
