"""Persistent compilation cache set up by ``import rotorjax`` (rotorjax._config.enable_compilation_cache)."""
import jax
import pytest

from rotorjax import _config


@pytest.fixture
def no_cache_dir(monkeypatch):
    """JAX's cache settings as if nothing had set them; restored afterwards."""
    saved = (jax.config.jax_compilation_cache_dir, jax.config.jax_persistent_cache_min_compile_time_secs)
    jax.config.update("jax_compilation_cache_dir", None)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
    monkeypatch.delenv("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", raising=False)
    yield
    jax.config.update("jax_compilation_cache_dir", saved[0])
    jax.config.update("jax_persistent_cache_min_compile_time_secs", saved[1])


def test_cache_folder_from_the_environment(no_cache_dir, monkeypatch, tmp_path):
    """ROTORJAX_CACHE_DIR sets the folder (created) and the 0.2 s threshold; empty turns the cache off; without
    it the user's cache folder ($XDG_CACHE_HOME/rotorjax/xla) is used."""
    monkeypatch.setenv("ROTORJAX_CACHE_DIR", str(tmp_path / "xla"))
    assert _config.enable_compilation_cache() == str(tmp_path / "xla")
    assert (tmp_path / "xla").is_dir()
    assert jax.config.jax_compilation_cache_dir == str(tmp_path / "xla")
    assert jax.config.jax_persistent_cache_min_compile_time_secs == _config.CACHE_MIN_COMPILE_SECS

    jax.config.update("jax_compilation_cache_dir", None)
    monkeypatch.setenv("ROTORJAX_CACHE_DIR", "")
    assert _config.enable_compilation_cache() is None
    assert jax.config.jax_compilation_cache_dir is None

    monkeypatch.delenv("ROTORJAX_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "home-cache"))
    assert _config.cache_dir() == str(tmp_path / "home-cache" / "rotorjax" / "xla")


def test_a_folder_the_user_chose_is_kept(no_cache_dir, monkeypatch, tmp_path):
    """A jax_compilation_cache_dir set before (by the user or $JAX_COMPILATION_CACHE_DIR) and a threshold the
    user changed are left alone."""
    jax.config.update("jax_compilation_cache_dir", str(tmp_path / "mine"))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 3.0)
    monkeypatch.setenv("ROTORJAX_CACHE_DIR", str(tmp_path / "other"))
    assert _config.enable_compilation_cache() == str(tmp_path / "mine")
    assert jax.config.jax_compilation_cache_dir == str(tmp_path / "mine")
    assert jax.config.jax_persistent_cache_min_compile_time_secs == 3.0
    assert not (tmp_path / "other").exists()

    jax.config.update("jax_compilation_cache_dir", None)
    assert _config.enable_compilation_cache() == str(tmp_path / "other")
    assert jax.config.jax_persistent_cache_min_compile_time_secs == 3.0      # not JAX's default: the user's
