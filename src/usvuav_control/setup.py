from glob import glob

from setuptools import find_packages, setup

package_name = 'usvuav_control'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['numpy'],
    zip_safe=True,
    maintainer='usvuav developers',
    maintainer_email='dev@usvuav.invalid',
    description='Adaptive fuzzy DSC controllers, hysteresis quantizer and link node of usvuav',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'usv_controller = usvuav_control.usv_controller_node:main',
            'quantizer_channel = usvuav_control.quantizer_channel_node:main',
            'uav_controller = usvuav_control.uav_controller_node:main'
        ],
    },
)
