train: ???            # dataset folder of arl-collect (manifest.json + *.tar)
batch_size: 120
num_workers: 2
offset: 5             # k of the (t, t+k) pairs of inverse, forward and ST-DIM
cameras: [central]    # add left, right for the lateral views (steering corrected)
shuffle_buffer: 1000
on_error: raise       # or skip: bad samples are counted and left out
pin_memory: false
