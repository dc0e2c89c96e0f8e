"""Packaging of hexapod_terrain; identical in every package of the workspace."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'hexapod_terrain'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed', 'data/*']},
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
    description=('Terrain footprint maps for the hexapod demining walker: grid terrain, '
                 'map_server files, seeded generators, complexity, and the terrain node.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'hexapod_terrain_gen = hexapod_terrain.tools.terrain_gen:main',
            'mapping_node = hexapod_terrain.mapping_node:main',
            'terrain_node = hexapod_terrain.terrain_node:main',
        ],
    },
)
