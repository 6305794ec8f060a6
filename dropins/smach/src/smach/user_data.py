"""Userdata: the key-value store of a container, and the view its states get of it.

``UserData`` is accessed as attributes or items (``ud.x``, ``ud['x']``), thread-safely. A missing
key raises ``KeyError`` (also an ``AttributeError``, so ``getattr(ud, 'x', default)`` works).

A container runs each state on a ``Remapper``: a view of the container's userdata that only lets
the state read its input keys and write its output keys, renaming each key through the state's
``remapping`` (the state's own name -> the container's name; a key not in it keeps its name):

- reading a key that is not an input key raises ``InvalidUserCodeError``;
- writing a key that is not an output key is an error that is logged and dropped (as in smach);
- reading an input key that is not also an output key gives a read-only ``Const`` view of
  objects with attributes, so a state cannot change its input through them.
"""
from __future__ import annotations

import copy
import threading
from collections.abc import Iterable, Mapping

import smach
from smach.exceptions import InvalidUserCodeError


class MissingKeyError(KeyError, AttributeError):
    """A userdata key that is not there (a KeyError, and an AttributeError for getattr)."""


class _KeysAsAttributes:
    """``obj.key`` reads and writes ``obj['key']`` (names starting with '_' are attributes)."""

    def __getattr__(self, name: str):
        if name.startswith('_'):
            raise AttributeError(name)
        return self[name]

    def __setattr__(self, name: str, value) -> None:
        if name.startswith('_'):
            object.__setattr__(self, name, value)
        else:
            self[name] = value


class UserData(_KeysAsAttributes):
    """A container's userdata (thread-safe)."""

    def __init__(self, **initial):
        object.__setattr__(self, '_data', dict(initial))
        object.__setattr__(self, '_lock', threading.RLock())

    # -- copying (pickle, copy.deepcopy): the keys, with a new lock
    def __getstate__(self) -> dict:
        with self._lock:
            return {'_data': dict(self._data)}

    def __setstate__(self, state: dict) -> None:
        self.__init__(**state['_data'])

    # -- mapping
    def keys(self) -> list[str]:
        with self._lock:
            return list(self._data)

    def __contains__(self, key) -> bool:
        with self._lock:
            return key in self._data

    def __getitem__(self, key: str):
        with self._lock:
            if key in self._data:
                return self._data[key]
            available = list(self._data)
        smach.logerr(f"Userdata key '{key}' not available. Available keys are: {available}")
        raise MissingKeyError(f"userdata has no key '{key}' (keys: {available})")

    def __setitem__(self, key: str, value) -> None:
        with self._lock:
            self._data[key] = value

    def __repr__(self) -> str:
        return f'UserData({self.keys()})'

    # -- bulk operations
    def update(self, other) -> None:
        """Copy every key of ``other`` (UserData, Remapper or mapping) into this userdata."""
        if isinstance(other, Mapping):
            items = dict(other)
        else:
            items = {k: other[k] for k in other.keys()}
        with self._lock:
            self._data.update(items)

    def extract(self, keys: Iterable[str], remapping: Mapping[str, str]) -> UserData:
        """A new UserData with (shallow copies of) ``keys``, each named by its state-local name
        (``remapping`` maps local names to these keys)."""
        local_of = {outer: local for local, outer in remapping.items()}
        if len(local_of) != len(remapping):
            smach.logerr(f'SMACH userdata remapping is not one-to-one: {dict(remapping)}')
        out = UserData()
        for key in keys:
            out[local_of.get(key, key)] = copy.copy(self[key])
        return out

    def merge(self, ud, keys: Iterable[str], remapping: Mapping[str, str]) -> None:
        """Copy ``keys`` of ``ud`` into this userdata, each renamed through ``remapping``."""
        for key in keys:
            self[remapping.get(key, key)] = copy.copy(ud[key])


def get_const(obj):
    """A read-only view of ``obj`` if it has attributes of its own, else ``obj``."""
    return Const(obj) if hasattr(obj, '__dict__') else obj


class Const:
    """Read-only wrapper of an input-only userdata value: attributes and items can be read (as
    read-only views again) but not set or deleted (TypeError, logged)."""

    def __init__(self, obj):
        object.__setattr__(self, '_obj', obj)

    def __getattr__(self, name: str):
        return get_const(getattr(self._obj, name))

    def __getitem__(self, key):
        return get_const(self._obj[key])

    def __setattr__(self, name: str, value) -> None:
        smach.logerr(f"Attempting to set '{name}' but this member is read-only.")
        raise TypeError(f"'{name}' is read-only: the key is an input key only of this state")

    def __delattr__(self, name: str) -> None:
        smach.logerr(f"Attempting to delete '{name}' but this member is read-only.")
        raise TypeError(f"'{name}' is read-only: the key is an input key only of this state")

    def __repr__(self) -> str:
        return f'Const({self._obj!r})'

    def __eq__(self, other) -> bool:
        return self._obj == (other._obj if isinstance(other, Const) else other)

    __hash__ = None


class Remapper(_KeysAsAttributes):
    """The view a state gets of its container's userdata (see the module docstring)."""

    def __init__(self, ud, input_keys=(), output_keys=(), remapping=None):
        object.__setattr__(self, '_ud', ud)
        object.__setattr__(self, '_input', frozenset(input_keys))
        object.__setattr__(self, '_output', frozenset(output_keys))
        object.__setattr__(self, '_map', dict(remapping or {}))

    def _remap(self, key: str) -> str:
        return self._map.get(key, key)

    def __getitem__(self, key: str):
        if key not in self._input:
            raise InvalidUserCodeError(
                f"Reading from SMACH userdata key '{key}' but the only keys that were declared "
                f'as input to this state were: {sorted(self._input)}. This key needs to be '
                'declared as input to this state.')
        value = self._ud[self._remap(key)]
        return value if key in self._output else get_const(value)

    def __setitem__(self, key: str, value) -> None:
        if key not in self._output:
            smach.logerr(f"Writing to SMACH userdata key '{key}' but the only keys that were "
                         f'declared as output from this state were: {sorted(self._output)}.')
            return
        self._ud[self._remap(key)] = value

    def __contains__(self, key) -> bool:
        return key in self._input and self._remap(key) in self._ud

    def keys(self) -> list[str]:
        """The state-local names of the declared input keys present in the userdata."""
        return [k for k in sorted(self._input) if self._remap(k) in self._ud]

    def update(self, other) -> None:
        """Copy ``other``'s keys into the container's userdata (unfiltered, as smach)."""
        self._ud.update(other)

    def __repr__(self) -> str:
        return f'Remapper(in={sorted(self._input)}, out={sorted(self._output)}, map={self._map})'
