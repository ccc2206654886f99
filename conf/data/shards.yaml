train: ???            # dataset folder of arl-collect (manifest.json + *.tar)
batch_size: 120
num_workers: auto     # loader processes; auto: 2 on a CPU, on a GPU the cores less one (at most 12)
offset: 5             # k of the (t, t+k) pairs of inverse, forward and ST-DIM
cameras: [central]    # add left, right for the lateral views (steering corrected)
shuffle_buffer: 1000
on_error: raise       # or skip: bad samples are counted and left out
pin_memory: auto      # auto: pinned when the batches go to a GPU
decode: workers       # or device: the workers pass JPEG bytes, decoded on the training device (nvJPEG on a GPU)
