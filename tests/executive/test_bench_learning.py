"""`hybridtree bench learning` pins every thread pool its references load, not only numpy's."""

import pytest

pytest.importorskip("threadpoolctl")


def test_one_thread_section_pins_the_references_thread_pools():
    from threadpoolctl import threadpool_info, threadpool_limits

    from executive.bench import learning

    if learning.missing_references(learning.REFERENCES):
        pytest.skip("the bench extra is not installed")
    learning.load_thread_pools()  # scipy's own OpenBLAS and scikit-learn's OpenMP load here
    apis = {pool["internal_api"] for pool in threadpool_info()}
    assert "openmp" in apis and "openblas" in apis
    with threadpool_limits(limits=1):
        assert all(pool["num_threads"] == 1 for pool in threadpool_info())
        assert set(learning.thread_pools().split(", ")) == {f"{api} 1" for api in apis}
