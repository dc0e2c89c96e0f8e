"""Packaging of hexapod_planner; identical in every package of the workspace."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'hexapod_planner'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Hexapod demining maintainers',
    maintainer_email='hexapod-maintainers@example.org',
    description=('Walking model of the hexapod: geometry, footholds, static stability, '
                 'stable action set, step transition and the (p, r) leg state; the planner node.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'planner_node = hexapod_planner.planner_node:main',
            'hexapod_model_bench = hexapod_planner.bench:main',
            'hexapod_route_bench = hexapod_planner.route_bench:main',
        ],
    },
)
