"""Packaging of hexapod_sim; identical in every package of the workspace."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'hexapod_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config',
         glob('config/*.yaml') + glob('config/*.rviz') + glob('config/*.json')),
        ('share/' + package_name + '/launch', glob('launch/*.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Hexapod demining maintainers',
    maintainer_email='hexapod-maintainers@example.org',
    description=('PyBullet-backed (or kinematic) simulated undercarriage of the hexapod, '
                 'the sim node, and the launcher of the whole graph.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_node = hexapod_sim.sim_node:main',
            'hexapod_urdf = hexapod_sim.bringup.urdf_tool:main',
            'hexapod_sim_bench = hexapod_sim.benchmarks.bench:main',
            'hexapod_launch = hexapod_sim.bringup.launcher:main',
            'hexapod_walk_watch = hexapod_sim.bringup.walk_watch:main',
            'hexapod_graph_bench = hexapod_sim.benchmarks.graph_bench:main',
            'hexapod_turn_bench = hexapod_sim.benchmarks.turn_bench:main',
            'hexapod_landing_error = hexapod_sim.benchmarks.landing_error:main',
            'hexapod_safety_audit_pybullet = hexapod_sim.benchmarks.pybullet_audit:main',
            'hexapod_record = hexapod_sim.recording.recorder_node:main',
            'hexapod_bag_render = hexapod_sim.recording.render:main',
            'hexapod_docs = hexapod_sim.docs.tool:main',
        ],
    },
)
