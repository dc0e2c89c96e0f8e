"""Message definitions as rosbag2 writes them into a bag: the ``ros2msg`` schema text.

An MCAP reader (Foxglove, ``ros2 bag``, ``mcap_ros2.decoder``) decodes a CDR message from
its schema alone, so the schema must carry the ``.msg`` text of the type *and* of every type
it uses: the type's own text, then for each dependency a line of 80 ``=``, a line
``MSG: pkg/Type`` and that type's text, the same layout rosbag2's MCAP storage writes.

The ``.msg`` files come from the interface packages' ``share/<pkg>/msg`` folders (found on
``AMENT_PREFIX_PATH`` on a ROS install, or under the Python prefix where the ROS wheels put
them).  ``tf2_msgs/msg/TFMessage`` is not among the pip-installed interfaces, so its text is
shipped here (:data:`SHIPPED_DEFINITIONS`); a recording can then carry ``/tf`` anywhere.

>>> print(message_definition('tf2_msgs/msg/TFMessage').splitlines()[0])
geometry_msgs/TransformStamped[] transforms
"""

from __future__ import annotations

from functools import lru_cache
import os
from pathlib import Path
import re
import sys

#: The ``.msg`` texts this workspace ships because no installed package may provide them.
SHIPPED_DEFINITIONS: dict[str, str] = {
    # tf2_msgs/msg/TFMessage.msg of ROS 2 Jazzy (geometry2).
    'tf2_msgs/msg/TFMessage': 'geometry_msgs/TransformStamped[] transforms\n',
}

#: Field types that are not messages.
PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'})

_SEPARATOR = '=' * 80
_TYPE = re.compile(r'^([A-Za-z][A-Za-z0-9_]*)/(?:msg/)?([A-Z][A-Za-z0-9_]*)$')


def canonical_type(type_name: str) -> str:
    """Return ``'pkg/msg/Type'`` for ``'pkg/msg/Type'`` or ``'pkg/Type'``; ValueError otherwise."""
    match = _TYPE.match(type_name)
    if match is None:
        raise ValueError(f'type: expected a message type like pkg/msg/Type, got {type_name!r}')
    return f'{match.group(1)}/msg/{match.group(2)}'


def share_roots() -> list[Path]:
    """Return the ``share`` folders searched for ``<pkg>/msg/<Type>.msg``, in order."""
    roots = [Path(prefix) / 'share'
             for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if prefix]
    roots.append(Path(sys.prefix) / 'share')
    return roots


def msg_text(type_name: str, roots: list[Path] | None = None) -> str:
    """Return the ``.msg`` text of one type (FileNotFoundError naming where it looked)."""
    name = canonical_type(type_name)
    if name in SHIPPED_DEFINITIONS:
        return SHIPPED_DEFINITIONS[name]
    package, _, message = name.split('/')
    searched = []
    for root in share_roots() if roots is None else roots:
        path = root / package / 'msg' / f'{message}.msg'
        searched.append(str(path))
        if path.is_file():
            return path.read_text()
    raise FileNotFoundError(f'{name}: no {message}.msg in {", ".join(searched)}')


def field_types(text: str, package: str) -> list[str]:
    """Return the message types (``pkg/msg/Type``) the fields of a ``.msg`` text use, in order."""
    found: list[str] = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        field_type, _, rest = line.partition(' ')
        if '=' in rest.split(' ', 1)[0] or '=' in field_type:
            continue  # a constant: always a primitive
        base = re.sub(r'\[.*\]$', '', field_type)
        base = re.sub(r'<=\d+$', '', base)
        if base in PRIMITIVES:
            continue
        if base == 'Header':
            base = 'std_msgs/Header'
        if '/' not in base:
            base = f'{package}/{base}'
        found.append(canonical_type(base))
    return found


@lru_cache(maxsize=None)
def _definition(type_name: str, roots: tuple[Path, ...] | None) -> str:
    root_list = None if roots is None else list(roots)
    top = canonical_type(type_name)
    parts = [msg_text(top, root_list).rstrip('\n')]
    seen = {top}
    queue = field_types(parts[0], top.split('/')[0])
    while queue:
        dependency = queue.pop(0)
        if dependency in seen:
            continue
        seen.add(dependency)
        text = msg_text(dependency, root_list).rstrip('\n')
        package, _, message = dependency.split('/')
        parts.append(f'{_SEPARATOR}\nMSG: {package}/{message}\n{text}')
        queue.extend(field_types(text, package))
    return '\n'.join(parts) + '\n'


def message_definition(type_name: str, roots: list[Path] | None = None) -> str:
    """Return the full ``ros2msg`` schema text of a type, dependencies included."""
    return _definition(type_name, None if roots is None else tuple(roots))
