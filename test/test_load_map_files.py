"""LoadMap over the wire: file:// URLs load, a huge image is refused, no content leaks."""

from pathlib import Path
import struct
import urllib.parse
import zlib

from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import LoadMap
import pytest

from hexapod_msgs_py import names
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_terrain.files import save_terrain
from hexapod_terrain.generators import generate
from rosenv import node_process, wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SECRET = 'password: hunter2-s3cr3t'


def _huge_png(path: Path) -> None:
    """Write a PNG header that claims 100000 x 100000 greyscale pixels."""
    def chunk(kind, data):
        return (struct.pack('>I', len(data)) + kind + data
                + struct.pack('>I', zlib.crc32(kind + data) & 0xFFFFFFFF))
    path.write_bytes(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack(
        '>IIBBBBB', 100_000, 100_000, 8, 0, 0, 0, 0)) + chunk(b'IEND', b''))


def _call(probe, client, url):
    future = client.call_async(LoadMap.Request(map_url=url))
    assert wait_for(future.done, probe, 30.0), url
    return future.result()


def test_load_map_reads_file_urls_and_refuses_bad_files_without_echoing_them(
        ros_probe, ros_domain, tmp_path):
    folder = tmp_path / 'my maps'
    expected = generate('flat:length=2.2')
    saved = save_terrain(expected, folder / 'flat course.yaml')
    notes = tmp_path / 'notes.yaml'
    notes.write_text(f'user: bob\n{SECRET}\nthis: : is not yaml\n')
    _huge_png(tmp_path / 'huge.png')
    huge = tmp_path / 'huge.yaml'
    huge.write_text('image: huge.png\nresolution: 0.02\norigin: [0, 0, 0]\nnegate: 0\n'
                    'occupied_thresh: 0.65\nfree_thresh: 0.196\n')
    with node_process('hexapod_terrain.terrain_node', '-p', 'terrain:=minefield:length=2.5',
                      domain_id=ros_domain) as proc:
        grids = []
        ros_probe.node.create_subscription(OccupancyGrid, names.FOOTPRINT_MAP_TOPIC,
                                           grids.append,
                                           qos_for_topic(names.FOOTPRINT_MAP_TOPIC))
        client = ros_probe.node.create_client(LoadMap, names.LOAD_MAP_SERVICE)
        assert client.wait_for_service(timeout_sec=30), proc.lines
        assert wait_for(lambda: grids, ros_probe), proc.lines

        url = 'file://' + urllib.parse.quote(str(saved))
        loaded = _call(ros_probe, client, url)
        assert loaded.result == LoadMap.Response.RESULT_SUCCESS, loaded.map.header.frame_id
        assert loaded.map.info.width == expected.cols
        assert wait_for(lambda: grids[-1].info.width == expected.cols, ros_probe)
        local = _call(ros_probe, client, 'file://localhost' + urllib.parse.quote(str(saved)))
        assert local.result == LoadMap.Response.RESULT_SUCCESS, local.map.header.frame_id

        missing = _call(ros_probe, client, 'file://' + str(tmp_path / 'gone.yaml'))
        assert missing.result == LoadMap.Response.RESULT_MAP_DOES_NOT_EXIST
        remote = _call(ros_probe, client, 'file://example.com/maps/x.yaml')
        assert remote.result != LoadMap.Response.RESULT_SUCCESS
        assert 'only local file:// URLs' in remote.map.header.frame_id

        leaked = _call(ros_probe, client, str(notes))
        assert leaked.result == LoadMap.Response.RESULT_INVALID_MAP_DATA
        reply = leaked.map.header.frame_id
        assert 'notes.yaml' in reply and 'not valid YAML' in reply
        assert 'hunter2' not in reply and 'bob' not in reply
        assert not any('hunter2' in line for line in proc.lines)

        bomb = _call(ros_probe, client, 'file://' + str(huge))
        assert bomb.result == LoadMap.Response.RESULT_INVALID_MAP_DATA
        assert 'huge.png' in bomb.map.header.frame_id
        assert 'more than the 4,000,000 pixels' in bomb.map.header.frame_id
        assert proc.running, proc.lines
        # The terrain loaded last is still the one served.
        assert grids[-1].info.width == expected.cols
