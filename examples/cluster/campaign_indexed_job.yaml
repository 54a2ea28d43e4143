# A campaign as a Kubernetes Indexed Job: N pods, each runs one shard into
# a shared volume; merge when the Job has completed.
#
#   kubectl apply -f examples/cluster/campaign_indexed_job.yaml
#   kubectl wait --for=condition=complete job/lpvev-campaign --timeout=2h
#   # then, in any pod or machine that mounts the volume:
#   lpvev campaign merge /data/shards/* -o /data/run_campaign
#
# The image holds the lpvev binary and examples/; the volume holds
# design.json (lpvev design examples/ch1_observer.toml -o design.json).
# JOB_COMPLETION_INDEX counts from 0, --shard from 1.
apiVersion: batch/v1
kind: Job
metadata:
  name: lpvev-campaign
spec:
  completions: 8                 # N
  parallelism: 8
  completionMode: Indexed
  backoffLimitPerIndex: 2        # retry a failed shard, not the whole Job
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.com/lpvev:latest
          env:
            - name: N
              value: "8"         # = completions
          command: ["/bin/sh", "-c"]
          args:
            - >-
              lpvev campaign /opt/lpvev/examples/campaign.toml
              --design /data/design.json
              --shard $((JOB_COMPLETION_INDEX + 1))/$N
              -o /data/shards/$((JOB_COMPLETION_INDEX + 1)) --quiet
          resources:
            requests: {cpu: "4", memory: 1Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: lpvev-data   # ReadWriteMany, shared by the pods
