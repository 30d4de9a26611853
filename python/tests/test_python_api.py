"""The Python conventions: errors with their fields, pickling, the GIL released, results."""

import pickle
import threading
import time

import numpy as np
import pytest

import cushionopt as co


def test_input_error_names_the_argument_and_suggests():
    with pytest.raises(co.InputError) as e:
        co.rank(["head-wieghted"])
    err = e.value
    assert isinstance(err, ValueError)
    assert err.input == "objectives"
    assert "head-wieghted" in err.message
    assert "head-weighted" in str(err)  # did you mean …?
    assert err.hint
    assert str(err).startswith("objectives")  # the Python argument, not the flag


def test_input_error_for_a_model_file_names_file_line_and_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[model]\nid = "bad"\n\n[[mass]]\nid = "head"\nmass_kg = -3\n')
    with pytest.raises(co.InputError) as e:
        co.Model.from_toml(bad)
    assert e.value.given == str(bad)
    assert e.value.line is not None


def test_unknown_builtin_model_and_cushion():
    with pytest.raises(co.InputError) as e:
        co.Model.built_in("weerapong2012")
    assert e.value.input == "model" and "weerapong2021" in str(e.value)
    with pytest.raises(co.InputError) as e:
        co.rank(cushion="vector-vicar")
    assert e.value.input == "cushion" and "vector-vicair" in str(e.value)


def test_bad_change_and_bad_speed():
    with pytest.raises(co.InputError) as e:
        co.Model.built_in().with_changes({"rear-tyres.stiffness": 3000})
    assert e.value.input == "changes"
    with pytest.raises(co.InputError) as e:
        co.rank(speed_m_s=-1.0)
    assert e.value.input == "speed_m_s"


def test_a_change_of_the_cushion_is_refused_by_every_catalogue_study():
    # Each catalogue cushion, and each design searched, brings its own damping: the change would
    # be overridden while said to be made. The library's studies refuse it themselves.
    damped = co.Model.built_in().with_changes({"cushion.damping": 900})
    for study in (
        lambda: co.rank(model=damped),
        lambda: co.robust_rank(model=damped, samples=2),
        lambda: co.optimize(model=damped),
    ):
        with pytest.raises(co.InputError) as e:
            study()
        assert (e.value.input, e.value.given) == ("changes", "cushion.damping")
        assert "has no effect" in e.value.message
    from cushionopt.population import Population, Uniform, evaluate_task
    drawn = Population(size=2, chair={"cushion.damping": Uniform(800.0, 900.0)})
    with pytest.raises(co.InputError) as e:
        evaluate_task(drawn, 0, 2)
    assert e.value.input == "changes" and "has no effect" in e.value.message


def test_choices_are_checked():
    with pytest.raises(co.InputError) as e:
        co.frf(spacing="logarithmic")
    assert e.value.input == "spacing"
    from cushionopt.population import Population, run_local
    with pytest.raises(co.InputError) as e:
        run_local(Population(size=0))
    assert e.value.input == "size"


def test_input_error_pickles_with_its_fields():
    with pytest.raises(co.InputError) as e:
        co.rank(["head-wieghted"])
    back = pickle.loads(pickle.dumps(e.value))
    assert (back.message, back.input, back.hint, str(back)) == (
        e.value.message, e.value.input, e.value.hint, str(e.value))


def test_objects_pickle_and_answer_the_same(clinic_csv):
    model = co.Model.built_in("weerapong2021").with_body_mass(70).with_changes(
        {"rear-tires.stiffness": "4kN/m"})
    catalog = co.Catalog.from_csv(clinic_csv)
    m2, c2 = pickle.loads(pickle.dumps(model)), pickle.loads(pickle.dumps(catalog))
    assert m2 == model and c2.ids == catalog.ids
    a = co.rank(["head-weighted"], model=model, catalog=catalog)
    b = co.rank(["head-weighted"], model=m2, catalog=c2)
    assert a.to_dict() == b.to_dict()
    r = pickle.loads(pickle.dumps(a))
    assert r.to_dict() == a.to_dict()
    f = co.frf(points=20)
    g = pickle.loads(pickle.dumps(f))
    np.testing.assert_array_equal(f.response, g.response)


def test_results_convert():
    r = co.rank(["head-weighted", "static-sag"])
    d = r.to_dict()
    assert d["rows"][0]["cushion"]["id"] == r.best.id
    html = r._repr_html_()
    assert html.startswith("<table>") and r.best.id in html
    # Each objective's heading carries its unit (SI, as the numbers are).
    assert "static-sag (m)" in html and "head-weighted (m/s2)" in html
    # A long table shows its first and last rows and says how many are left out.
    front = co.front(["head-weighted", "static-sag"])
    long_html = front._repr_html_()
    n = len(front._rows())
    assert n > 16 and f"{n - 15} more rows" in long_html and long_html.count("<tr>") == 12 + 3 + 2
    t = co.simulate(["bump:20mm:0.1m"], 1.0)
    assert t.unit == "m/s2" and "peak (m/s2)" in t._repr_html_()
    pd = pytest.importorskip("pandas")
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df["id"]) == [x.id for x in r.rows]
    assert "head-weighted" in df.columns
    t = co.simulate(["flat:0.2m", "bump:13mm:60mm", "flat:0.5m"], 1.0).to_pandas()
    assert list(t.columns) == ["output", "peak", "peak_time_s", "rms"]


def test_help_reads_well():
    doc = co.rank.__doc__
    assert "objectives" in doc and "iso8608:C" in doc and "Returns" in doc
    assert co.frf.__doc__ and co.simulate.__doc__ and co.exposure.__doc__


def _long_call():
    # About a tenth of a second or more of library work: a 200 m rough road, all DOFs.
    return co.simulate(["iso8608:C:200m"], 1.0, outputs="all", seed=3)


def test_gil_is_released_while_the_library_computes():
    """A pure-Python counter thread advances while another thread is inside the library.

    Were the GIL held for the call, no Python bytecode could run in between and the counter would
    stand still for the call's whole length (up to the interpreter's switch before the call);
    the test counts, so it holds on a loaded machine too (it needs only that the counter thread
    is scheduled at all during a call of 0.1 s or more).
    """
    stop = threading.Event()
    count = [0]

    def counter():
        while not stop.is_set():
            count[0] += 1

    _long_call()  # warm
    t = threading.Thread(target=counter)
    t.start()
    try:
        time.sleep(0.01)
        before = count[0]
        cpu0 = time.thread_time()
        _long_call()
        cpu = time.thread_time() - cpu0
        during = count[0] - before
    finally:
        stop.set()
        t.join()
    assert cpu > 0.02, "the call should do measurable work in this thread"
    # 10 000 increments are well under a millisecond of the counter's time.
    assert during > 10_000, f"the counter advanced only {during} times during the call"


def test_two_threads_compute_at_once():
    """Two threads inside the library at the same time: their calls overlap in time.

    Each thread records when each of its calls enters and leaves. With the GIL held for a call,
    the other thread could run no Python (take no timestamp, enter no call) until it returned,
    so calls would overlap by at most a switch interval (5 ms) each; with it released they
    overlap for most of their length. The overlap is asserted, not a speed-up: on two idle cores
    it comes with one (bench/python_bindings.py measures it), on a loaded machine it still holds.
    """
    calls = {"a": [], "b": []}

    def work(name):
        for _ in range(3):
            t0 = time.perf_counter()
            _long_call()
            calls[name].append((t0, time.perf_counter()))

    _long_call()  # warm
    threads = [threading.Thread(target=work, args=(n,)) for n in calls]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    overlap = sum(max(0.0, min(a1, b1) - max(a0, b0))
                  for a0, a1 in calls["a"] for b0, b1 in calls["b"])
    inside = min(sum(e - s for s, e in calls[n]) for n in calls)
    assert overlap > 0.5 * inside, (overlap, inside)
