from glob import glob

from setuptools import find_packages, setup

package_name = 'usvuav_msgs_py'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/scenarios', glob('config/scenarios/*.yaml')),
        ('share/' + package_name + '/config/schemes', glob('config/schemes/*.yaml')),
        ('share/' + package_name + '/config/dask', glob('config/dask/*.yaml')),
        ('share/' + package_name + '/config/dds', glob('config/dds/*.xml')),
    ],
    install_requires=['numpy', 'PyYAML', 'rosbags'],
    zip_safe=True,
    maintainer='usvuav developers',
    maintainer_email='dev@usvuav.invalid',
    description='Topic names, QoS profiles, message packing and parameter schema of usvuav',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [],
    },
)
