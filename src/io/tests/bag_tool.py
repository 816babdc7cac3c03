#!/usr/bin/python3
"""Debian's ROS1 bag tools as a cross-check for the io tests (run with /usr/bin/python3).

  bag_tool.py dump BAG        one line per connection (conn TOPIC TYPE MD5) and per message
  bag_tool.py write BAG MODE LIVOX_DEF JPEG PNG
                              writes a bag with python rosbag (MODE: none, bz2, lz4): IMU,
                              livox CustomMsg (real md5 and definition, via a dynamic message
                              class from LIVOX_DEF), CompressedImage from the JPEG and PNG files
"""
import sys
import rosbag, genpy, genpy.dynamic
from sensor_msgs.msg import Imu, CompressedImage

def stamp(m):
    return '%d' % m.header.stamp.to_nsec()

def dump(path):
    bag = rosbag.Bag(path)
    for c in bag._connections.values():
        print('conn', c.topic, c.datatype, c.md5sum)
    for topic, m, t in bag.read_messages():
        kind = m._type
        if kind == 'sensor_msgs/Imu':
            a, w = m.linear_acceleration, m.angular_velocity
            print('imu', topic, stamp(m), '%.9g %.9g %.9g %.9g %.9g %.9g' % (w.x, w.y, w.z, a.x, a.y, a.z))
        elif kind == 'sensor_msgs/PointCloud2':
            names = ','.join('%s:%d:%d' % (f.name, f.offset, f.datatype) for f in m.fields)
            print('pc2', topic, stamp(m), m.width, m.height, m.point_step, names)
        elif kind == 'sensor_msgs/Image':
            print('img', topic, stamp(m), m.width, m.height, m.encoding, m.step, sum(bytearray(m.data)))
        elif kind == 'sensor_msgs/CompressedImage':
            print('cimg', topic, stamp(m), m.format, len(m.data))
        elif kind == 'sensor_msgs/NavSatFix':
            print('fix', topic, stamp(m), '%.9f %.9f %.4f %d' % (m.latitude, m.longitude, m.altitude, m.status.status))
        elif kind.endswith('/CustomMsg'):
            p = m.points[-1] if m.points else None
            last = '%d %.6g %.6g %.6g %d %d' % (p.offset_time, p.x, p.y, p.z, p.reflectivity, p.line) if p else '-'
            print('livox', topic, stamp(m), m.timebase, m.point_num, len(m.points), last)
        elif kind == 'velodyne_msgs/VelodyneScan':
            print('velo', topic, stamp(m), len(m.packets), m.packets[0].stamp.to_nsec() if m.packets else 0,
                  len(m.packets[0].data) if m.packets else 0)
        else:
            print('other', topic, kind)
    bag.close()

def write(path, mode, livox_def, jpeg, png):
    comp = {'none': 'none', 'bz2': 'bz2', 'lz4': 'lz4'}[mode]
    bag = rosbag.Bag(path, 'w', compression=comp)
    defn = open(livox_def).read()
    classes = genpy.dynamic.generate_dynamic('livox_ros_driver/CustomMsg', defn)
    Custom, Point = classes['livox_ros_driver/CustomMsg'], classes['livox_ros_driver/CustomPoint']
    t0 = 1700000000 * 10**9
    for i in range(20):  # 200 Hz IMU for 0.1 s
        m = Imu()
        m.header.stamp = genpy.Time(0, t0 + i * 5000000)
        m.header.frame_id = 'imu'
        m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = 0.01 * i, -0.02, 0.03
        m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = 0.0, 0.1 * i, 1.0
        bag.write('/livox/imu', m, m.header.stamp)
    for s in range(2):
        c = Custom()
        c.header.stamp = genpy.Time(0, t0 + s * 100000000)
        c.header.frame_id = 'livox_frame'
        c.timebase = t0 + s * 100000000
        c.lidar_id = 1
        c.rsvd = [0, 0, 0]
        for k in range(100):
            p = Point()
            p.offset_time = k * 1000
            p.x, p.y, p.z = 1.0 + k, -0.5 * k, 0.25
            p.reflectivity, p.tag, p.line = k % 256, 0x10, k % 6
            c.points.append(p)
        c.point_num = len(c.points)
        bag.write('/livox/lidar', c, c.header.stamp)
    for s, (fmt, f) in enumerate([('jpeg', jpeg), ('png', png)]):
        m = CompressedImage()
        m.header.stamp = genpy.Time(0, t0 + 50000000 + s * 100000000)
        m.format = 'mono8; %s compressed mono8' % fmt
        m.data = open(f, 'rb').read()
        bag.write('/left_camera/image/compressed', m, m.header.stamp)
    bag.close()

if __name__ == '__main__':
    if sys.argv[1] == 'dump':
        dump(sys.argv[2])
    else:
        write(*sys.argv[2:7])
